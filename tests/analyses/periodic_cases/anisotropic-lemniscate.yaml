# Anisotropic diagonal gains on the Gerono lemniscate of 0.8 m at 0.7 rad/s with tangent heading.
name: anisotropic-lemniscate
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [300, 120, 200]
  K2: [150, 250, 100]
  R:  [120, 260, 30]
trajectory:
  type: lemniscate
  size: 0.8
  angular_rate: 0.7
  heading: tangent
