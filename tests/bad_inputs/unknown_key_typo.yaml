# a misspelt key
# expect: unknown_key_typo.yaml:8:3: robot.wheel_raduis: |unknown key 'wheel_raduis' in robot; did you mean 'wheel_radius'? (allowed: mass, yaw_inertia, wheel_inertia, wheel_radius, wheel_distance, wheel_angle_deg)
name: bad-case
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_raduis: 0.03812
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
