# a key with no value
# expect: null_value.yaml:5:3: robot.mass: |must be a number, got null (allowed: a number, e.g. 9.58, -0.5 or 1e-3)
name: bad-case
robot:
  mass:
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [200, 200, 200]
  K2: [200, 200, 100]
  R: [200, 200, 30]
trajectory:
  type: circle
  radius: 0.5
  angular_rate: 0.5
initial_state:
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
