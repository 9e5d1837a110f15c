# a number where the gains mapping belongs
# expect: gains_not_mapping.yaml:10:8: gains: |must be a mapping, got a number (allowed: a mapping of K1, K2, R)
name: bad-case
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains: 5
trajectory:
  type: circle
  radius: 0.5
  angular_rate: 0.5
initial_state:
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
