# a pose of two numbers
# expect: wrong_vector_length.yaml:19:9: initial_state.pose: |must be a list of 3 numbers, got a list of 2 (allowed: [number, number, number])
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
  type: circle
  radius: 0.5
  angular_rate: 0.5
initial_state:
  pose: [0, 0]
  velocity: [0, 0, 0]
