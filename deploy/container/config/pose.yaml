# deploy/config/pose.yaml with the UDP inputs bound to every interface of the container (compose.yaml);
# nothing else differs (tests/integration/container checks it).
# pitsense-pose: GNSS/INS -> /pitsense/pose (nav_msgs/Odometry) + /pitsense/gnss/fix.
# Every key is required (the defaults are stated here, once). Units in the key names.
input:
  kind: udp                       # udp | tcp | serial
  udp_bind: "0.0.0.0:5601"      # pitsense-sim --nmea-udp default
  tcp_connect: "127.0.0.1:5602"   # a receiver's NMEA TCP server (kind: tcp; pose is the client)
  serial_device: /dev/ttyUSB0     # kind: serial (a pty or a udev symlink works too)
  serial_baud: 115200             # 300 .. 4000000 (the termios rates)
  serial_framing: 8N1             # data bits 5-8, parity N|E|O, stop bits 1|2
  serial_flow_control: none       # none | rtscts | xonxoff
  reconnect_initial_s: 0.5        # wait after a lost or failed TCP/serial link, doubling while
  reconnect_max_s: 5.0            # ... attempts fail, up to this
  stale_timeout_s: 1.0            # no epoch for this long -> diagnostics ERROR "input stale"
  watchdog_s: 2.0                 # tcp/serial: no byte for this long -> close and reconnect
  setup_lines: []                 # tcp/serial: raw receiver commands sent on every connect,
                                  # one per item, CR LF appended (see deploy/config/field/pose.yaml)
  source: nmea                    # nmea: GGA (+HDT/PASHR/GST/RMC) drive the pose;
                                  # ins: GPFPD / GPCHC / #INSPVAA records drive it
time:
  leap_seconds: 18                # GPS - UTC (for GPFPD/GPCHC/INSPVA GPS week/seconds)
  reference_year: 2026            # resolves RMC's 2-digit year (window +-50 years)
site:
  origin: {lat_deg: 38.88, lon_deg: 121.53, alt_m: 10.0}   # alt_m: ellipsoidal height (HAE)
  geoid_separation_fallback_m: 0.0  # used when GGA has no geoid separation; null = degrade
  max_distance_m: 20000           # a fix farther from the origin (horizontal) is invalid:
  max_height_m: 3000              # ... or farther up/down in site ENU; diagnostics ERROR
                                  # "far from the site origin" (a wrong origin, another site)
vehicle:
  antenna_lever_m: [0.0, 0.0, 2.5]      # primary GNSS antenna in base_link (x fwd, y left, z up)
  ins_lever_m: [0.0, 0.0, 2.5]          # INS reference point in base_link (source: ins)
  attitude_mount_rpy_deg: [0.0, 0.0, 0.0]  # attitude device body (FLU) in base_link
epoch:
  close_when: {heading: true, attitude: true, sigma: true, velocity: false}  # all present -> emit
  same_epoch_tolerance_s: 0.002
  max_heading_age_s: 0.2
  max_attitude_age_s: 0.2
  max_sigma_age_s: 1.5
  max_velocity_age_s: 0.2
  max_open_s: 0.05                # emit an incomplete epoch after waiting this long
  max_ins_quality_age_s: 1.0      # source ins: an INS record takes the fix quality of a GGA at
                                  # most this old (steady time), else it counts as single (degraded)
covariance:
  floor_rtk_fixed_m: [0.01, 0.02]   # [horizontal, vertical] 1-sigma floors per fix quality
  floor_rtk_float_m: [0.3, 0.5]
  floor_dgps_m: [1.0, 2.0]
  floor_single_m: [3.0, 5.0]
  floor_other_m: [10.0, 15.0]
  heading_sigma_deg: 0.1            # when the device reports none
  roll_pitch_sigma_deg: 0.2
  unknown_angle_sigma_rad: 3.2
  max_valid_horizontal_sigma_m: 0.05  # GST above this -> degraded even if RTK fixed
  velocity_sigma_mps: 0.05
  max_twist_dt_s: 0.5
output:
  fix_frame_id: gnss
  tf_period_s: 0.0                # 0: every pose; else at most one transform per period (pose time)
  diagnostics_period_s: 1.0
