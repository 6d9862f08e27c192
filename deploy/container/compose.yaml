# The pitsense services on one host, one container each, on a bridge network of their own
# (docs/deployment.md "Containers"). Images: deploy/container/build.sh (localhost/pitsense,
# localhost/pitsense-pcd; no registry needed).
#   podman-compose -f deploy/container/compose.yaml up -d                # real sensors
#   podman-compose -f deploy/container/compose.yaml -f deploy/container/compose.sim.yaml up -d
#                                                                        # + the simulator
#   docker compose -f deploy/container/compose.yaml [-f deploy/container/compose.sim.yaml] up -d
# The simulator lives in its own file (compose.sim.yaml, also profile "sim"): Debian 12's
# podman-compose 1.0.3 ignores `profiles:` and would start it with the real sensors.
#
# DDS: Cyclone with deploy/container/dds/cyclonedds-compose.xml, the site profile
# (deploy/dds/cyclonedds-site.xml: unicast peers, multicast off, MTU-sized datagrams) whose
# peers are the service names below, resolved by the network's DNS (podman aardvark-dns,
# docker's embedded DNS). A peer that does not resolve within 5 s of start-up stops the service
# with exit 1 and the error in its log; `restart: on-failure` starts it again.
# Mounts, all read-only and side by side (none inside another): configs at
# /etc/pitsense/config, DDS XML at /etc/pitsense/dds, scenes at /etc/pitsense/scenes. timesync,
# pose and the gateway read deploy/container/config/ (the shipped configs with their inputs bound
# to the container's interfaces instead of 127.0.0.1); assembler and conditioner deploy/config/.
# Hardening: read-only root, no capabilities, no-new-privileges, user 10001 (the image's).
# Real sensors: the synchronizer and the GNSS receiver send UDP to this host; publish the
# ports (below, commented) or run timesync and pose with `network_mode: host` and the
# site profile of deploy/dds (docs/deployment.md section 1).
x-service: &service
  image: localhost/pitsense:latest
  restart: on-failure
  read_only: true
  cap_drop: [ALL]
  security_opt: [no-new-privileges]
  user: "10001:10001"
  networks: [pitsense]
  environment:
    PITSENSE_DDS: cyclone
    PITSENSE_DOMAIN: "0"
    CYCLONEDDS_URI: file:///etc/pitsense/dds/cyclonedds-compose.xml
  volumes:
    - ../config:/etc/pitsense/config:ro
    - ./dds:/etc/pitsense/dds:ro

services:
  recorder:
    <<: *service
    image: localhost/pitsense-pcd:latest
    command: [recorder, --out, /var/lib/pitsense/clouds]
    volumes:
      - ./dds:/etc/pitsense/dds:ro
      - clouds:/var/lib/pitsense/clouds
  conditioner:
    <<: *service
    command: [conditioner, --config, /etc/pitsense/config/conditioner.yaml]
  assembler:
    <<: *service
    command: [assembler, --config, /etc/pitsense/config/assembler.yaml]
  pose:
    <<: *service
    command: [pose, --config, /etc/pitsense/config/pose.yaml]
    volumes:
      - ./config:/etc/pitsense/config:ro
      - ./dds:/etc/pitsense/dds:ro
    # ports: ["5601:5601/udp"]      # NMEA from the GNSS/INS receiver
  timesync:
    <<: *service
    command: [timesync, --config, /etc/pitsense/config/timesync.yaml]
    volumes:
      - ./config:/etc/pitsense/config:ro
      - ./dds:/etc/pitsense/dds:ro
    # ports: ["5600:5600/udp"]      # frames from the synchronizer
  gateway:                          # viewers: http://<host>:8765/ and ws://<host>:8765
    <<: *service
    command: [gateway, --config, /etc/pitsense/config/gateway.yaml]
    volumes:
      - ./config:/etc/pitsense/config:ro
      - ./dds:/etc/pitsense/dds:ro
    ports: ["127.0.0.1:8765:8765"]  # this host only; publish it to the mine network deliberately

networks:
  pitsense: {}

volumes:
  clouds: {}
