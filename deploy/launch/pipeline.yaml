# The perception pipeline on a real shovel: `pitsense launch deploy/launch/pipeline.yaml`
# (run from the repository or install root: relative paths in args/config are relative to the
# current working directory). Keys and defaults: services/launch/README.md.
env:
  PITSENSE_DDS: cyclone
processes:
  # GPS-time synchronizer: LiDAR frames get GPS stamps; everything downstream needs it.
  - name: timesync
    command: pitsense-timesync
    config: deploy/config/timesync.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.5
  # RTK GNSS/INS -> site-frame pose.
  - name: pose
    command: pitsense-pose
    config: deploy/config/pose.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.5
  # Scan frames + pose -> one point cloud per swing sweep.
  - name: assembler
    command: pitsense-assembler
    config: deploy/config/assembler.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.2
  # Outlier removal / smoothing of each assembled cloud.
  - name: conditioner
    command: pitsense-conditioner
    config: deploy/config/conditioner.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
