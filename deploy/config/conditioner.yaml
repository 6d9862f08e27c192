# pitsense-conditioner: the conditioning chain (common/cloud, paper §4.1–4.2).
# Every key is required; unknown keys are errors. Units in the key names.
# Topics (common/bus/include/pitsense/bus/topics.hpp): /pitsense/cloud/assembled (PointCloud2,
# one sweep) in, /pitsense/cloud/conditioned (same fields and header) and /pitsense/diagnostics
# out; /<machine>/pitsense/... on a host with a machine name (PITSENSE_MACHINE).
# Live path: /pitsense/cloud/live_frames (one frame each, the assembler's live path) in,
# /pitsense/cloud/live (the live window, same fields) out.
live:                             # the live cloud (common/cloud/README.md "Live cloud"); optional
  enabled: true
  window_s: 2.0                   # [s] frames this far before the newest are in the window
  rate_hz: 10.0                   # [Hz] ticks: condition what arrived, publish the window if changed
  reorder_frames: 4               # a frame up to this many behind its LiDAR's newest is still taken;
                                  # a frame's points are final this many frames after its context
  stall_warn_s: 0.5               # [s] no live frame this long (after they flowed): WARN, frozen
diagnostics_period_s: 1.0         # [s] diagnostics also follow every conditioned cloud
queue_depth: 2                    # clouds waiting; beyond it the oldest is dropped (counted)
coverage_max_gap_s: 0.5           # [s] a longer hole between received sweeps is reported as
                                  # sweeps lost upstream (healthy sweeps abut within a frame)
prefault_heap_mib: 256            # [MiB] heap touched at start and kept, so the first sweeps do
                                  # not page-fault their buffers in (0..960; optional, 0: off).
                                  # The chain peaks ~120 MB above a 1M-point sweep's cloud
chain:
  threads: 1                      # worker threads per stage; output bytes do not depend on it
  neighbours:
    mode: auto                    # auto | organized | kdtree (auto: range-image window when the
                                  # cloud carries frame/beam, nanoflann kd-tree otherwise)
    window_frames: 2              # organized window: frames either side
    window_beams: 2               # organized window: beams either side
  # Order of the stages, each at most once (a list; one comma-separated string works too).
  stages: [grid_outliers, statistical_outliers, bilateral, voxel]
  grid_outliers:                  # global outliers: largest connected region (Fig. 5b)
    cell_m: 0.5
    connectivity: 26              # 6 | 26
    min_component_points: 200     # also keep every region with at least this many points (0: only the largest)
    linking: range_aware          # cells | range_aware (cells, plus range-image neighbours i, j with
                                  # |p_i - p_j| <= link_spacing_mul * min(s_i, s_j), s = measured spacing)
    link_spacing_mul: 4.0         # range_aware only, >= 1
    min_component_frames: 3       # range_aware only: also keep every region spanning at least
                                  # this many frames, or this many beams of one frame (a far
                                  # object whose ground does not return); 0: off
  statistical_outliers:           # local outliers (k-NN distance d_i)
    mode: range_aware             # global: mean d_i > mean + stddev_mul * sigma (PCL) | range_aware:
                                  # median d_i / median_{j in kNN(i)} d_j > ratio_max
    k: 16
    stddev_mul: 2.0               # global only
    ratio_max: 3.0                # range_aware only, >= 1
    min_neighbours: 4             # range_aware only: a point with fewer neighbours in its window,
    sparse_spacing_m: 0.15        # the nearest of them farther than this [m] and none with
                                  # 2 * min_neighbours of its own within ratio_max times its d_j, is
                                  # an outlier (a droplet in the sky among other droplets metres
                                  # away; a thin pole's top has few neighbours, but its pole
                                  # below it); 0..k, >= 0
  bilateral:                      # eq. 6–12
    k: 16
    sigma_c_m: 0.10               # Wc, spatial [m]
    sigma_s: 0.1                  # Ws on 1 - |n_i . n_j| [-] (0 disables)
    sigma_h_m: 0.03               # Wh on the height over the tangent plane [m] (0 disables)
    iterations: 1
  voxel:                          # eq. 13–18
    mode: fixed                   # fixed | adaptive (split blocks holding > max_points)
    leaf_m: 0.05
    max_points: 8                 # adaptive only
    min_leaf_m: 0.0125            # adaptive only
