# a full gain that is not symmetric
# expect: nonsymmetric_gain.yaml:13:21: gains.R[1][0]: |is not symmetric: [0][1] = 1 but [1][0] = 0 (allowed: a symmetric gain, [0][1] = [1][0])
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
  R: [[200, 1, 0], [0, 200, 0], [0, 0, 30]]
trajectory:
  type: circle
  radius: 0.5
  angular_rate: 0.5
initial_state:
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
