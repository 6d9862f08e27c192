# The paper's test site (Li et al., §5, Table 1): six landmark objects 5-20 m from the LiDARs,
# with the ruler-measured heights of Table 1. Two LMS5xx at +-45 deg (paper Fig. 2b), swept by
# the platform's swing; RTK/INS at 100 Hz (paper §3). The LiDARs run at their finest angular
# step (0.1667 deg, which the LMS5xx offers at 25 Hz; the paper's 50 Hz mode allows 0.3333 deg)
# and the swing is slowed to a mapping pass of 12 deg/s: the height error is dominated by the
# vertical beam spacing at the top edges (58 mm at 10 m with 0.3333 deg), see the accuracy
# section of the README. One forward and one backward sweep in 38 s (demo length).
# Keys and defaults: common/sim/README.md.
seed: 7
duration_s: 38
start_utc: "2026-06-01T00:00:00Z"
conditions: day
site:
  origin: {lat_deg: 38.88, lon_deg: 121.53, alt_m: 10.0}   # Dalian University of Technology
  ground_z_m: 0.0
objects:                           # height_m = top above ground (ground truth, Table 1)
  - {name: material_stack, shape: cone, center_m: [12.0, 0.0], radius_m: 2.0, height_m: 1.53}
  - {name: door, shape: box, center_m: [9.0, 4.0], size_m: [1.0, 0.1, 2.2], yaw_deg: 20, height_m: 2.2}
  - {name: fence, shape: fence, center_m: [-4.0, 10.0], length_m: 6.0, yaw_deg: 0, height_m: 1.49, post_spacing_m: 2.0, rail_count: 2}
  - {name: tree, shape: tree, center_m: [15.0, -8.0], trunk_radius_m: 0.15, crown_radius_m: 1.2, height_m: 3.62}
  - {name: building, shape: box, center_m: [-6.0, -14.0], size_m: [8.0, 5.0, 4.15], yaw_deg: 10, reflectivity: 0.6}
  - {name: human, shape: cylinder, center_m: [6.0, -5.0], radius_m: 0.25, height_m: 1.82, reflectivity: 0.4}
platform:
  position_m: [0.0, 0.0]           # swing axis, site frame
  swing: {from_deg: -100, to_deg: 100, rate_deg_s: 12, accel_deg_s2: 40, dwell_s: 0.5}
lidars:
  - {id: left,  yaw_deg: 45,  step_deg: 0.1667, rate_hz: 25}
  - {id: right, yaw_deg: -45, step_deg: 0.1667, rate_hz: 25}
gnss: {rate_hz: 100, horizontal_sigma_m: 0.008, vertical_sigma_m: 0.015, heading_sigma_deg: 0.1}
