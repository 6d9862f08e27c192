# The simulator for deploy/container/compose.yaml (a dry run without sensors): the paper's test
# site on real time, sending its synchronizer frames and NMEA to the timesync and pose
# containers by name. Scenes are mounted read-only at /etc/pitsense/scenes.
#   podman-compose -f deploy/container/compose.yaml -f deploy/container/compose.sim.yaml up -d
services:
  sim:
    image: localhost/pitsense:latest
    profiles: [sim]
    restart: "no"
    read_only: true
    cap_drop: [ALL]
    security_opt: [no-new-privileges]
    user: "10001:10001"
    networks: [pitsense]
    depends_on: [timesync, pose]
    command: [sim, --scene, /etc/pitsense/scenes/paper.yaml, --time, real,
              --sync-udp, "timesync:5600", --nmea-udp, "pose:5601"]
    volumes:
      - ../scenes:/etc/pitsense/scenes:ro
