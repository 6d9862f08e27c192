# A dense material pile face in front of the shovel (the dig face): overlapping cones on a
# bench, finest LMS5xx step (0.1667 deg at 25 Hz), a slow swing over the face.
seed: 21
duration_s: 16
site:
  origin: {lat_deg: 38.88, lon_deg: 121.53, alt_m: 10.0}
  ground_z_m: 0.0
  ground_reflectivity: 0.2
objects:
  - {name: bench, shape: box, center_m: [16.0, 0.0], size_m: [4.0, 20.0, 2.5], reflectivity: 0.3}
  - {name: pile_a, shape: cone, center_m: [11.0, -5.0], radius_m: 3.5, height_m: 3.2, reflectivity: 0.3}
  - {name: pile_b, shape: cone, center_m: [10.0, 0.0], radius_m: 4.0, height_m: 3.8, reflectivity: 0.3}
  - {name: pile_c, shape: cone, center_m: [11.0, 5.5], radius_m: 3.0, height_m: 2.6, reflectivity: 0.3}
  - {name: boulder, shape: cylinder, center_m: [6.5, 2.5], radius_m: 0.6, height_m: 0.9, reflectivity: 0.35}
platform:
  position_m: [0.0, 0.0]
  swing: {from_deg: -60, to_deg: 60, rate_deg_s: 15, accel_deg_s2: 30, dwell_s: 0.5}
lidars:
  - {id: left,  yaw_deg: 45,  step_deg: 0.1667, rate_hz: 25}
  - {id: right, yaw_deg: -45, step_deg: 0.1667, rate_hz: 25}
