# pitsense secure domain: who may publish and subscribe what (DDS Security access control).
# deploy/security/make-pki.sh turns this file into the signed governance and one signed
# permissions document per service identity. Topics are ROS 2 names (/pitsense/...); the script
# writes the DDS names (rt/pitsense/...). '*' matches within and across '/' (fnmatch, as the DDS
# Security permissions topic expressions). Anything not listed is denied.

# Subject of every identity certificate: <service>.<host> is the CN.
organization: pitsense
country: AU
domains: {min: 0, max: 230}     # every domain id Cyclone's access control accepts (the bus: 0..232)
validity_days: 365              # identity certificates and permissions grants

# One identity per service and host. "local" is the single-host layout (pitsense demo).
hosts:
  local:   [timesync, pose, assembler, conditioner, recorder, gateway, record]
  sensors: [timesync, pose]
  compute: [assembler, conditioner]
  control: [recorder, gateway, record]

# Every identity may publish these (its own health).
all:
  publish: [/pitsense/diagnostics]

services:
  timesync:     # LiDAR frames, the viewer scans and its clock status
    publish: [/pitsense/lidar/*/frame, /pitsense/lidar/*/scan, /pitsense/lidar/*/time/status,
              /pitsense/time/status]
  pose:         # its status is its /pitsense/diagnostics entry
    publish: [/pitsense/pose, /pitsense/gnss/fix, /tf]
  assembler:    # /tf_static: the LiDAR mounts it assembles with; live_frames: the live path
    subscribe: [/pitsense/lidar/*/frame, /pitsense/pose]
    publish: [/pitsense/cloud/assembled, /pitsense/cloud/live_frames, /tf_static]
  conditioner:  # the sweep cloud, and the live cloud from the live frames
    subscribe: [/pitsense/cloud/assembled, /pitsense/cloud/live_frames]
    publish: [/pitsense/cloud/conditioned, /pitsense/cloud/live]
  recorder:     # read-only
    subscribe: [/pitsense/cloud/assembled, /pitsense/cloud/conditioned, /pitsense/cloud/live,
                /pitsense/lidar/*/frame, /pitsense/pose, /pitsense/diagnostics]
  gateway:      # read-only: the off-shovel consumers' bridge
    subscribe: [/pitsense/cloud/conditioned, /pitsense/cloud/assembled, /pitsense/cloud/live,
                /pitsense/pose,
                /pitsense/gnss/fix, /pitsense/lidar/*/scan, /pitsense/time/status,
                /pitsense/diagnostics, /tf, /tf_static]
  record:       # read-only: pitsense record, every topic to MCAP
    subscribe: [/pitsense/*, /tf, /tf_static]

# Governance: every RTPS message (discovery, liveliness, data) is encrypted and authenticated
# between participants (rtps_protection ENCRYPT, discovery and liveliness protected); only
# authenticated participants join (no unauthenticated participants, join access control on);
# read and write access control on every topic. On top of that the payloads listed here are
# encrypted end to end with the writer's own key (data_protection ENCRYPT): the clouds, the
# frames they are made of and the machine's position are what the mine network must not show
# to other vendors' machines. Status and diagnostics keep only the RTPS-level encryption (one
# AES-GCM pass instead of two on small, frequent samples).
data_encrypt: [/pitsense/cloud/*, /pitsense/lidar/*/frame, /pitsense/pose, /pitsense/gnss/fix]
