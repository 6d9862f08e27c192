# The pipeline fed by the simulated shovel (two LMS5xx, GNSS/INS and the sync box on
# loopback): `pitsense launch deploy/launch/sim-pipeline.yaml` from the repository root.
# Keys and defaults: services/launch/README.md.
env:
  PITSENSE_DDS: cyclone
processes:
  # Simulator first, so the devices the pipeline connects to exist when it starts.
  - name: sim
    command: pitsense-sim
    args: [--scene, deploy/scenes/paper.yaml, --time, real]
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 5}
    max_restarts: 3
    stop_timeout_s: 3
    ready_delay_s: 1.0
  - name: timesync
    command: pitsense-timesync
    config: deploy/config/timesync.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.5
  - name: pose
    command: pitsense-pose
    config: deploy/config/pose.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.5
  - name: assembler
    command: pitsense-assembler
    config: deploy/config/assembler.yaml
    restart: on-failure
    restart_backoff_s: {initial: 0.5, max: 10}
    max_restarts: 5
    stop_timeout_s: 5
    ready_delay_s: 0.2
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
