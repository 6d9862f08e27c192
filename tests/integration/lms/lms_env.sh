# Sourced by run_lms.sh and run_lms_replay.sh: an isolated DDS domain, non-default loopback
# ports (NMEA time, CoLa base) and $work/timesync.yaml in direct mode on those ports.
# Needs $src and $work; sets PITSENSE_DOMAIN, base, time_port, cola_base.
export PITSENSE_DOMAIN=$(( 100 + ($$ % 100) ))
base=$(( 40000 + ($$ % 500) * 20 ))
time_port=$((base + 2)); cola_base=$((base + 10))
sed -e "s/^mode: .*/mode: direct/" \
    -e "s/127.0.0.1:5603/127.0.0.1:$time_port/" \
    -e "s/127.0.0.1:2111/127.0.0.1:$cola_base/" \
    -e "s/127.0.0.1:2112/127.0.0.1:$((cola_base + 1))/" \
    "$src/deploy/config/timesync.yaml" > "$work/timesync.yaml"
