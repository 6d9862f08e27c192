# The perception pipeline on a real shovel: `pitsense launch deploy/launch/pipeline.yaml`
# (run from the repository or install root: relative paths in args/config are relative to the
# current working directory). Keys and defaults: services/launch/README.md.
# Configs for real sensors live in deploy/config/field/ (bind addresses of the sensor LAN, the
# devices' serial settings and set-up lines, per-machine values marked SET; docs/calibration.md
# says how to measure them). The simulator's configs are deploy/config/*.yaml
# (deploy/launch/sim-pipeline.yaml).
env:
  PITSENSE_DDS: cyclone
  # PITSENSE_MACHINE: shovel_07   # this machine's namespace in a fleet: /shovel_07/pitsense/...,
                                  # frames shovel_07/base_link (docs/deployment.md §11); unset:
                                  # /pitsense/... (one machine on the domain)
processes:
  # GPS-time synchronizer: LiDAR frames get GPS stamps; everything downstream needs it.
  # deploy/config/field/timesync.yaml: the sensor-network addresses, the LMS login password from
  # PITSENSE_LMS_PASSWORD, and the transmission latency to calibrate (docs/calibration.md).
  - name: timesync
    command: pitsense-timesync
    config: deploy/config/field/timesync.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.5
  # RTK GNSS/INS -> site-frame pose.
  - name: pose
    command: pitsense-pose
    config: deploy/config/field/pose.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.5
  # Scan frames + pose -> one point cloud per swing sweep.
  - name: assembler
    command: pitsense-assembler
    config: deploy/config/field/assembler.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.2
  # Outlier removal / smoothing of each assembled cloud. Its config holds no sensor or
  # simulator value (filter scales in metres), so the field uses the shipped one.
  - name: conditioner
    command: pitsense-conditioner
    config: deploy/config/conditioner.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
  # Viewers off the DDS network: Foxglove WebSocket and the browser view at http://127.0.0.1:8765/
  # (deploy/config/gateway.yaml binds loopback: open it to the mine network deliberately).
  - name: gateway
    command: pitsense-gateway
    config: deploy/config/gateway.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
