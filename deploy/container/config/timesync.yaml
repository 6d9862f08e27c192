# deploy/config/timesync.yaml with the UDP inputs bound to every interface of the container (compose.yaml);
# nothing else differs (tests/integration/container checks it).
# pitsense-timesync: LiDAR frames in GPS-derived UTC. Every key is required (defaults stated
# here, once). Units in the key names.
mode: hardware_sync              # hardware_sync (synchronizer UDP frames) | direct (CoLa TCP)
hardware_sync:
  udp_bind: "0.0.0.0:5600"     # pitsense-sim --sync-udp default
  time_valid_from: sync_flags    # sync_flags (kTimeValid bit of every frame) | nmea
gnss_time:                       # the gate: nothing from a LiDAR before GNSS time is valid
  nmea_udp_bind: "0.0.0.0:5603"  # NMEA (ZDA/RMC) for direct mode or time_valid_from: nmea;
                                   # its own port: pitsense-pose owns the main NMEA stream
  nmea_output_latency_s: 0.020   # receiver emits an epoch this long after its time of validity
  leap_seconds: 18
  reference_year: 2026
  max_age_s: 2.0                 # newest valid time indication may be this old
  min_valid_messages: 3          # consecutive valid indications before the gate opens
direct:                          # one CoLa TCP client per LiDAR (common/timesync LmsSession)
  connect_timeout_s: 2.0
  reconnect_initial_s: 0.5       # backoff after a lost connection, doubling ...
  reconnect_max_s: 5.0           # ... up to this; back to initial after a start-up that streamed
  dialect: cola_b                # cola_a | cola_b: must match the port (LMS5xx: 2111 CoLa-A, 2112 CoLa-B by default)
  configure: true                # log in and write scan mode, output and filters; false: the device
                                 # is set up with SOPAS (identify, check state, subscribe only)
  login:
    user_level: 3                # 2 maintenance, 3 authorised client, 4 service
    password_from: default       # default: SICK's factory password of the level ("client" for 3;
                                 # the simulator's) | env | file
    password_env: PITSENSE_LMS_PASSWORD      # with password_from: env
    password_file: /etc/pitsense/lms-password  # with password_from: file (first line)
  expected_device: LMS5          # DeviceIdent name must start with this ("" = any device)
  echoes: 1                      # LMDscandatacfg: echoes 1..5 in the output
  rssi: true                     # RSSI channels in the output
  echo_filter: first             # FREchoFilter: first | all | last | unchanged (not written)
  particle_filter: off           # LFPparticle: on | off | unchanged
  particle_threshold_mm: 500     # with particle_filter: on
  fog_filter: off                # MSsuppmode: on | off | unchanged
  verify_scan_config: true       # read LMPscancfg back, refuse a device running another mode
  answer_timeout_s: 3.0          # per start-up request
  busy_timeout_s: 30.0           # SCdevicestate "busy" for longer -> start-up fails, reconnect
  busy_poll_s: 0.5               # SCdevicestate re-poll while busy
  watchdog_scan_periods: 25      # no scan for this many scan periods -> reconnect (0.5 s at 50 Hz)
  tcp_keepalive_idle_s: 5        # TCP keepalive: first probe after this much silence [s] ...
  tcp_keepalive_interval_s: 1    # ... then every [s] ...
  tcp_keepalive_count: 3         # ... dead after this many unanswered probes
  wire_latency_s: 0.0005         # transmission tick -> host arrival (subtracted)
  estimator_window: 256          # TickToUtcEstimator samples
  estimator_min_samples: 16
  max_lock_residual_us: 5000.0   # estimator residual RMS above this -> not locked
lidars:
  - id: left
    index: 0                     # lidar index in the sync frames
    cola_tcp: "127.0.0.1:2111"   # direct mode (pitsense-sim --cola-tcp-base 2111)
    scan_frequency_hz: 50        # LMS5xx mode (mLMPsetscancfg): 25/35/50/75/100 Hz ...
    angular_step_deg: 0.3333     # ... with a step the rate allows (finest 0.1667 @ 25 .. 0.6667 @ 100)
    transmission_latency_s: 0.040375   # first beam -> synchronizer arrival (sim: 40 ms + U[0, 0.75 ms])
    subtract_device_tx_delay: false    # true: also subtract (tx ticks - start ticks); latency = wire only
    range_min_m: 0.7
    range_max_m: 80.0
    time_jump_tolerance_s: 0.005
    max_gap: 1000
  - id: right
    index: 1
    cola_tcp: "127.0.0.1:2112"
    scan_frequency_hz: 50
    angular_step_deg: 0.3333
    transmission_latency_s: 0.040375
    subtract_device_tx_delay: false
    range_min_m: 0.7
    range_max_m: 80.0
    time_jump_tolerance_s: 0.005
    max_gap: 1000
output:
  status_period_s: 1.0           # /pitsense/time/status and /pitsense/diagnostics
