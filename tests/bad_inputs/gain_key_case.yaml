# a gain key in lower case (a misspelt required key: one line, not also 'K2 is missing')
# expect: gain_key_case.yaml:12:3: gains.k2: |unknown key 'k2' in gains; did you mean 'K2'? (allowed: K1, K2, R)
name: bad-case
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [200, 200, 200]
  k2: [200, 200, 100]
  R: [200, 200, 30]
trajectory:
  type: circle
  radius: 0.5
  angular_rate: 0.5
initial_state:
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
