# a name over 80 characters
# expect: name_too_long.yaml:3:7: name: |got 81 characters (allowed: 1 to 80 printable characters)
name: nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn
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
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
