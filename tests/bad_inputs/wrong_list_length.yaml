# a gain of two numbers
# expect: wrong_list_length.yaml:11:7: gains.K1: |must be a 3×3 gain, got a list of 2 (allowed: a list of 3 numbers (diagonal) or a symmetric 3x3 list of lists)
name: bad-case
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [200, 200]
  K2: [200, 200, 100]
  R: [200, 200, 30]
trajectory:
  type: circle
  radius: 0.5
  angular_rate: 0.5
initial_state:
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
