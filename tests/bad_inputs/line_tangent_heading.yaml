# line takes a number only
# expect: line_tangent_heading.yaml:18:12: trajectory.heading: |must be a number, got the text 'tangent' (allowed: a number, e.g. 9.58, -0.5 or 1e-3)
name: bad-case
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [200, 200, 200]
  K2: [200, 200, 100]
  R: [200, 200, 30]
trajectory:
  type: line
  start: [0, 0]
  velocity: [0.1, 0]
  heading: tangent
