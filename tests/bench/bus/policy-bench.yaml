# DDS Security policy of the bus benchmark (tests/bench/bus/run.sh secure rows): one publisher
# and one subscriber identity on the bench topics, protected as the clouds are in
# deploy/security/policy.yaml (RTPS ENCRYPT + data ENCRYPT).
organization: pitsense
country: AU
domains: {min: 0, max: 230}
validity_days: 2
hosts:
  local: [bench_pub, bench_sub]
services:          # the subscriber says "matched" on <topic>/ready (bus_bench.cpp, bus_probe.cpp)
  bench_pub:
    publish: [/pitsense/bench/*]
    subscribe: [/pitsense/bench/*/ready]
  bench_sub:
    subscribe: [/pitsense/bench/*]
    publish: [/pitsense/bench/*/ready]
data_encrypt: [/pitsense/bench/*]
