# pitsense-timesync: LiDAR frames in GPS-derived UTC. Every key is required (defaults stated
# here, once). Units in the key names.
mode: hardware_sync              # hardware_sync (synchronizer UDP frames) | direct (CoLa TCP)
hardware_sync:
  udp_bind: "127.0.0.1:5600"     # pitsense-sim --sync-udp default
  time_valid_from: sync_flags    # sync_flags (kTimeValid bit of every frame) | nmea
gnss_time:                       # the gate: nothing from a LiDAR before GNSS time is valid
  nmea_udp_bind: "127.0.0.1:5603"  # NMEA (ZDA/RMC) for direct mode or time_valid_from: nmea;
                                   # its own port: pitsense-pose owns the main NMEA stream
  nmea_output_latency_s: 0.020   # receiver emits an epoch this long after its time of validity
  leap_seconds: 18
  reference_year: 2026
  max_age_s: 2.0                 # newest valid time indication may be this old
  min_valid_messages: 3          # consecutive valid indications before the gate opens
direct:
  connect_timeout_s: 2.0
  reconnect_initial_s: 0.5       # backoff after a lost connection, doubling ...
  reconnect_max_s: 5.0           # ... up to this
  login: true                    # sMN SetAccessMode 3 (client) before configuring
  dialect: cola_b                # cola_a | cola_b
  wire_latency_s: 0.0005         # transmission tick -> host arrival (subtracted)
  estimator_window: 256          # TickToUtcEstimator samples
  estimator_min_samples: 16
  max_lock_residual_us: 5000.0   # estimator residual RMS above this -> not locked
lidars:
  - id: left
    index: 0                     # lidar index in the sync frames
    cola_tcp: "127.0.0.1:2111"   # direct mode (pitsense-sim --cola-tcp-base 2111)
    transmission_latency_s: 0.040375   # first beam -> synchronizer arrival (sim: 40 ms + U[0, 0.75 ms])
    subtract_device_tx_delay: false    # true: also subtract (tx ticks - start ticks); latency = wire only
    range_min_m: 0.7
    range_max_m: 80.0
    time_jump_tolerance_s: 0.005
    max_gap: 1000
  - id: right
    index: 1
    cola_tcp: "127.0.0.1:2112"
    transmission_latency_s: 0.040375
    subtract_device_tx_delay: false
    range_min_m: 0.7
    range_max_m: 80.0
    time_jump_tolerance_s: 0.005
    max_gap: 1000
output:
  status_period_s: 1.0           # /pitsense/time/status and /pitsense/diagnostics
