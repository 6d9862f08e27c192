# pitsense-record and pitsense-replay: the pitsense topics <-> one MCAP file (ros2 profile).
# Every key is required. Units in the key names.
lidars: [left, right]             # /pitsense/lidar/<id>/{frame,scan,time/status} are recorded
progress_period_s: 5.0            # pitsense-record prints a "progress:" line with the counts this often
mcap:
  chunk_size_bytes: 4194304       # a chunk is closed (zstd-compressed, indexed) at this size
  zstd_level: 3                   # 1..19
  message_encoding: cdr           # cdr: ros2 profile, ros2msg schemas (ROS 2 tools, pitsense replay);
                                  # protobuf: the gateway's Foxglove schemas (topics without one,
                                  # the scan frames, are left out; replay needs cdr)
replay:
  wait_for_subscribers_s: 2.0     # before the first message, wait up to this for a reader on every topic
  linger_s: 1.0                   # after the last message, keep the writers this long (reliable delivery)
