# pitsense-assembler: ScanFrames + poses -> one PointCloud2 per sweep in the site frame.
# Every key is required (the defaults are stated here, once). Units in the key names.
# Conventions (common/assembly/README.md): lidar_<id> scans in its x-y plane, beam at sensor angle
# theta (ScanFrame, 0 = centre beam) points along (cos theta, sin theta, 0); xyz_m/rpy_deg: pose in
# base_link, R = Rz(yaw) Ry(pitch) Rx(roll). roll 90 = vertical scan plane (as in common/sim).
lidars:                                   # must match deploy/scenes/paper.yaml (left +45, right -45)
  - {id: left,  xyz_m: [0.0, 0.0, 2.0], rpy_deg: [90.0, 0.0, 45.0],  min_range_m: 0.05, max_range_m: 80.0}
  - {id: right, xyz_m: [0.0, 0.0, 2.0], rpy_deg: [90.0, 0.0, -45.0], min_range_m: 0.05, max_range_m: 80.0}
interpolation:
  method: local_fit               # nearest | linear (lerp + slerp) | lagrange (paper eq. 1-5) | local_fit
  lagrange_n: 3                   # lagrange: samples nearest the beam time (also local_fit's fallback); ranges: common/assembly/README.md
  fit_window_s: 0.2               # local_fit: least-squares window [T - this, T + this]; frames wait this long
  fit_degree: 2                   # local_fit: polynomial degree
  max_extrapolation_s: 0.02       # beyond the pose history: allowed up to this, then refused
  history_samples: 2000           # pose samples kept (20 s at 100 Hz)
deskew:
  per_beam: true                  # false: one pose per frame (the paper), at the centre beam
  knot_spacing_beams: 16          # exact pose every N beams, linear between; 1 = every beam
echo: first                       # first | last | strongest | all (after range gating)
edge:                             # edge returns (common/assembly/include/pitsense/assembly/edge.hpp)
  enabled: true                   # move silhouette returns with a partial footprint onto the edge
  rssi_counts_per_db: 7.142       # RSSI counts per dB of received power (pitsense-sim's LMS5xx:
                                  # 254 counts over 35.56 dB; calibrate for a real device)
  beam_sigma_mrad: 0.90           # power profile across the scan direction, 1 sigma (pitsense-sim:
                                  # five sub-rays of the 4.7 mrad LMS511 PRO HR beam)
  min_drop_db: 1.0                # smaller RSSI drops below the neighbour are not a partial footprint
  same_surface_m: 0.1             # neighbours within max(this, same_surface_steps x r x step) in
  same_surface_steps: 3.0         # range are on the same surface
sweep:
  reversal_hysteresis_deg: 1.0    # yaw retreat from its extreme that marks a swing reversal
  dwell_band_deg: 0.5             # yaw within +-this counts as standing still
  dwell_min_s: 0.3                # standing still this long is a dwell: one cut, at its start
  min_duration_s: 1.0             # a reversal/dwell cut this soon after the previous one is dropped
                                  # (a guard against spurious cuts, below the shortest half-swing)
  max_duration_s: 30.0            # a sweep ends after this long at the latest
  max_yaw_span_deg: 360.0         # ... or after this much yaw
  idle_timeout_s: 1.0             # no frame for this long (wall time): the sweep ends (end of input)
  flush_on_shutdown: true         # SIGINT/SIGTERM: publish the partial sweep
  # Early end (optional keys, absent = off): the swing stopped = |yaw rate| below this, the
  # rate measured over stop_rate_window_s of pose samples, for stop_hold_s. One cut where the
  # first still window began; re-armed after moving for stop_hold_s. 0: off.
  stop_rate_deg_s: 0.0
  stop_rate_window_s: 0.1
  stop_hold_s: 0.05
queues:
  max_pose_wait_s: 0.5            # a frame waits this long (wall time) for the poses after it (> fit_window_s)
  max_waiting_frames: 200         # frames waiting for poses (oldest dropped, counted)
  max_pending_frames: 6000        # transformed frames not yet in a published sweep
  max_output_sweeps: 4            # completed sweeps not yet published
  max_live_frames: 200            # live frames not yet published (optional)
live:                             # the live path (optional section; absent = off)
  enabled: true                   # every frame once more on /pitsense/cloud/live_frames, for the live cloud
  pose: bracketing                # bracketing: linear between the samples around its beams, as soon
                                  # as they exist (never extrapolated) | final: the sweep's pose
  stall_warn_s: 0.1               # [s] a frame unbracketed this long: pose stall, diagnostics WARN
output:
  frame_id: site
  base_frame_id: base_link        # parent frame of the mounts on tf_static (the pose child frame)
  diagnostics_period_s: 1.0
