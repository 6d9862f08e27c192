# Multi-host tests: the paper's site objects that a short, fast swing sees, so that a 6 s
# simulated run gives about three sweeps (swing -40..40 deg at 60 deg/s, dwell 0.3 s).
# Keys and defaults: common/sim/README.md.
seed: 7
duration_s: 6
start_utc: "2026-06-01T00:00:00Z"
conditions: day
site:
  origin: {lat_deg: 38.88, lon_deg: 121.53, alt_m: 10.0}
  ground_z_m: 0.0
objects:
  - {name: material_stack, shape: cone, center_m: [12.0, 0.0], radius_m: 2.0, height_m: 1.53}
  - {name: door, shape: box, center_m: [9.0, 4.0], size_m: [1.0, 0.1, 2.2], yaw_deg: 20, height_m: 2.2}
  - {name: tree, shape: tree, center_m: [15.0, -8.0], trunk_radius_m: 0.15, crown_radius_m: 1.2, height_m: 3.62}
  - {name: human, shape: cylinder, center_m: [6.0, -5.0], radius_m: 0.25, height_m: 1.82, reflectivity: 0.4}
platform:
  position_m: [0.0, 0.0]
  swing: {from_deg: -40, to_deg: 40, rate_deg_s: 60, accel_deg_s2: 200, dwell_s: 0.3}
lidars:
  - {id: left,  yaw_deg: 45,  step_deg: 0.3333, rate_hz: 50}
  - {id: right, yaw_deg: -45, step_deg: 0.3333, rate_hz: 50}
gnss: {rate_hz: 100, horizontal_sigma_m: 0.008, vertical_sigma_m: 0.015, heading_sigma_deg: 0.1}
