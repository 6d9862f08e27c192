# One container per service plus the simulator, each with its config mounted read-only.
# Host networking keeps DDS discovery and the sensor UDP ports simple on a shovel computer;
# for a multi-host site use deploy/dds/cyclonedds-site.xml (unicast peers, multicast off) and set
# CYCLONEDDS_URI per host (docs/deployment.md).
#   docker compose -f deploy/container/compose.yaml up
x-service: &service
  image: pitsense:latest
  build: {context: ../.., dockerfile: deploy/container/Dockerfile}
  network_mode: host
  restart: on-failure
  environment:
    PITSENSE_DDS: cyclone
    PITSENSE_DOMAIN: "0"
  volumes:
    - ../config:/etc/pitsense:ro
    - ../scenes:/etc/pitsense/scenes:ro
    - ../dds:/etc/pitsense/dds:ro

services:
  sim:
    <<: *service
    command: [sim, --scene, /etc/pitsense/scenes/paper.yaml, --time, real]
  timesync:
    <<: *service
    command: [timesync, --config, /etc/pitsense/timesync.yaml]
  pose:
    <<: *service
    command: [pose, --config, /etc/pitsense/pose.yaml]
  assembler:
    <<: *service
    command: [assembler, --config, /etc/pitsense/assembler.yaml]
  conditioner:
    <<: *service
    command: [conditioner, --config, /etc/pitsense/conditioner.yaml]
  recorder:
    <<: *service
    command: [recorder, --out, /var/lib/pitsense/clouds]
    volumes:
      - clouds:/var/lib/pitsense/clouds

volumes:
  clouds: {}
