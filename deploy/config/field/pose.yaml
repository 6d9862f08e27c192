# pitsense-pose on a real shovel: a NovAtel SPAN GNSS/INS on a serial port (INSPVAA at 100 Hz,
# GPGGA for the fix quality). Same keys as deploy/config/pose.yaml (services/pose/README.md);
# the values here are for the machine, not the simulator. Lines marked SET are per site or per
# machine and must be edited before the first run; docs/calibration.md says how to measure them.
# Check with: pitsense-pose --config /etc/pitsense/pose.yaml --validate
input:
  kind: serial                    # udp | tcp | serial
  # kind: udp only. A receiver that sends NMEA over the sensor LAN: bind this host's address on
  # that LAN (never 127.0.0.1, which a remote device cannot reach; 0.0.0.0 = every interface).
  udp_bind: "192.168.0.10:5601"
  # kind: tcp only. The receiver's NMEA/ASCII TCP server (NovAtel ICOM1 listens on 3001).
  tcp_connect: "192.168.0.50:3001"
  # kind: serial. A stable name: the udev link /dev/serial/by-id/usb-<vendor>_<serial>-if00-port0
  # of the USB adapter (ls -l /dev/serial/by-id/), or a fixed /dev/ttySn / /dev/ttyUSBn.
  # The service needs the dialout group (deploy/systemd/pitsense-pose.service).
  serial_device: /dev/ttyUSB0     # SET
  # INSPVAA at 100 Hz is ~23 kB/s: 460800 Bd. Set the receiver's port to the same before the first
  # run (NovAtel: SERIALCONFIG COM1 460800 N 8 1 N ON, then SAVECONFIG), not as a set-up line:
  # a baud change in the middle of a session drops the link.
  serial_baud: 460800
  serial_framing: 8N1
  serial_flow_control: none       # none | rtscts (only with RTS/CTS wired) | xonxoff (never with binary logs)
  reconnect_initial_s: 0.5
  reconnect_max_s: 5.0
  stale_timeout_s: 0.5            # 50 missed 100 Hz records -> diagnostics ERROR "input stale"
  watchdog_s: 2.0                 # no byte for 2 s -> close, reopen, send the set-up lines again
  # Sent on every connect, CR LF appended (NovAtel OEM7 commands on the port they arrive on).
  setup_lines:
    - "UNLOGALL THISPORT"
    - "LOG THISPORT INSPVAA ONTIME 0.01"
    - "LOG THISPORT GPGGA ONTIME 0.1"
    - "LOG THISPORT GPZDA ONTIME 1"
  # A dual-antenna GNSS without INS (source: nmea, close_when {heading: true, attitude: false,
  # sigma: false, velocity: false}) on a NovAtel:
  #   ["UNLOGALL THISPORT", "LOG THISPORT GPGGA ONTIME 0.01", "LOG THISPORT GPHDT ONTIME 0.01",
  #    "LOG THISPORT GPGST ONTIME 0.01", "LOG THISPORT GPZDA ONTIME 1"]
  # on a u-blox ZED-F9P (NMEA rates per navigation solution; the F9P's own rate is set with
  # u-center or UBX-CFG-RATE, which is binary and not a set-up line):
  #   ["$PUBX,40,GGA,0,1,0,0,0,0*5B", "$PUBX,40,GST,0,1,0,0,0,0*5A", "$PUBX,40,ZDA,0,1,0,0,0,0*45",
  #    "$PUBX,40,GSV,0,0,0,0,0,0*59"]
  source: ins                     # INSPVAA drive the pose; GGA gives only their fix quality
time:
  leap_seconds: 18                # GPS - UTC, in force since 2017-01-01 (IERS Bulletin C)
  reference_year: 2026            # resolves RMC's 2-digit year (window +-50 years)
site:
  # SET: the RTK base station (its published coordinates, ellipsoidal height HAE). While this is
  # 0/0/0 every fix is refused (diagnostics ERROR "far from the site origin"): no pose is ever
  # published at the wrong place.
  origin: {lat_deg: 0.0, lon_deg: 0.0, alt_m: 0.0}
  geoid_separation_fallback_m: null  # INSPVA heights are HAE; a GGA without N degrades the pose
  max_distance_m: 5000            # the pit's extent around the base station
  max_height_m: 500
vehicle:
  # SET (measured, docs/calibration.md section 1): base_link is the slew-ring centre on the
  # ground plane of the tracks, x forward along the boom, y left, z up.
  antenna_lever_m: [0.0, 0.0, 0.0]      # SET: primary antenna phase centre in base_link
  ins_lever_m: [0.0, 0.0, 0.0]          # SET: the INS output point (NovAtel: the IMU centre unless
                                        # SETINSTRANSLATION USER moved it) in base_link
  attitude_mount_rpy_deg: [0.0, 0.0, 0.0]  # SET: INS body (FLU) in base_link; 0 when the IMU
                                           # frame is aligned with the house (SETINSROTATION RBV)
epoch:
  close_when: {heading: false, attitude: false, sigma: false, velocity: false}  # unused by INS records
  same_epoch_tolerance_s: 0.002
  max_heading_age_s: 0.2
  max_attitude_age_s: 0.2
  max_sigma_age_s: 1.5
  max_velocity_age_s: 0.2
  max_open_s: 0.05
  max_ins_quality_age_s: 0.5      # GGA at 10 Hz: five missed GGA -> the INS record counts as single
covariance:
  floor_rtk_fixed_m: [0.01, 0.02]   # [horizontal, vertical] 1-sigma floors per fix quality
  floor_rtk_float_m: [0.3, 0.5]
  floor_dgps_m: [1.0, 2.0]
  floor_single_m: [3.0, 5.0]
  floor_other_m: [10.0, 15.0]
  heading_sigma_deg: 0.1            # INSPVA has no sigmas (INSSTDEV would): SPAN dual-antenna class
  roll_pitch_sigma_deg: 0.05
  unknown_angle_sigma_rad: 3.2
  max_valid_horizontal_sigma_m: 0.05
  velocity_sigma_mps: 0.05
  max_twist_dt_s: 0.5
output:
  fix_frame_id: gnss
  tf_period_s: 0.0                # 0: every pose; else at most one transform per period (pose time)
  diagnostics_period_s: 1.0
