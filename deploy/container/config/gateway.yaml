# deploy/config/gateway.yaml bound to every interface of the container (compose.yaml publishes the
# port); nothing else differs (tests/integration/container checks it).
# pitsense-gateway: DDS topics -> Foxglove WebSocket (foxglove.websocket.v1, protobuf) and the
# browser view at http://<bind>/ (services/gateway/README.md). Every key is required unless
# marked optional; unknown keys are errors. Units in the key names.
bind: 0.0.0.0:8765                # HOST:PORT: every interface of the container (compose.yaml publishes the port)
                                  # deliberately (e.g. 0.0.0.0:8765 or one interface's address)
diagnostics_period_s: 1.0         # [s] the gateway's counters on /pitsense/diagnostics
# machines: [shovel_07, shovel_08]  # optional (fleet): every channel once per machine, from
                                  # /<machine>/pitsense/... and advertised as /<machine><as>
client:                           # per WebSocket client
  queue_max_bytes: 33554432       # [B] queued for one client besides its newest message; beyond
                                  # it the oldest large message (a cloud) is dropped first
  queue_max_messages: 512         # messages queued for one client (same policy)
  large_message_bytes: 65536      # [B] what counts as a large message
  queue_max_control: 64           # unanswered control messages (advertise, status) before the
                                  # client is taken for dead and disconnected
  max_message_bytes: 65536        # [B] a client frame larger than this: disconnected (counted)
  handshake_timeout_s: 5          # [s] HTTP request + WebSocket handshake must finish within
  idle_timeout_s: 30              # [s] no pong to the keep-alive pings: disconnected
  max_clients: 64                 # further WebSocket upgrades get HTTP 503 (counted)
channels:                         # one advertised channel each; type: cloud | pose | transform |
                                  # fix | scan | diagnostics | time_status; as: advertised name
                                  # (optional, default topic); voxel_m: cloud decimation [m]
                                  # (optional, 0 = off; fixed-grid centroids, common/cloud)
  - {topic: /pitsense/cloud/conditioned, type: cloud}
  - {topic: /pitsense/cloud/assembled, type: cloud, voxel_m: 0.05}
  - {topic: /pitsense/pose, type: pose}
  - {topic: /pitsense/pose, type: transform, as: /tf}
  - {topic: /pitsense/gnss/fix, type: fix}
  - {topic: /pitsense/lidar/left/scan, type: scan}
  - {topic: /pitsense/lidar/right/scan, type: scan}
  - {topic: /pitsense/diagnostics, type: diagnostics}
  - {topic: /pitsense/time/status, type: time_status}
