# Close variant of paper.yaml: the six Table 1 objects at 4-8 m (dense returns, steep angles).
seed: 11
duration_s: 19
site:
  origin: {lat_deg: 38.88, lon_deg: 121.53, alt_m: 10.0}
  ground_z_m: 0.0
objects:
  - {name: material_stack, shape: cone, center_m: [6.0, 0.0], radius_m: 1.5, height_m: 1.53}
  - {name: door, shape: box, center_m: [4.5, 3.0], size_m: [1.0, 0.1, 2.2], yaw_deg: 30}
  - {name: fence, shape: fence, center_m: [-2.0, 6.0], length_m: 4.0, yaw_deg: 0, height_m: 1.49}
  - {name: tree, shape: tree, center_m: [6.0, -4.0], trunk_radius_m: 0.15, crown_radius_m: 1.0, height_m: 3.62}
  - {name: building, shape: box, center_m: [-3.0, -8.0], size_m: [5.0, 3.0, 4.15], yaw_deg: 10, reflectivity: 0.6}
  - {name: human, shape: cylinder, center_m: [3.5, -2.5], radius_m: 0.25, height_m: 1.82, reflectivity: 0.4}
platform:
  position_m: [0.0, 0.0]
  swing: {from_deg: -100, to_deg: 100, rate_deg_s: 25, accel_deg_s2: 40, dwell_s: 0.5}
lidars:
  - {id: left,  yaw_deg: 45,  step_deg: 0.3333, rate_hz: 50}
  - {id: right, yaw_deg: -45, step_deg: 0.3333, rate_hz: 50}
