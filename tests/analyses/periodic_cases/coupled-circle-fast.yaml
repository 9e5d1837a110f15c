# Full symmetric gains on a constant-heading circle of 0.1 m at 6 rad/s: the planar velocity sweeps the
# disc of 0.6 m/s, where a frozen A is unstable, so no common quadratic V exists.
name: coupled-circle-fast
robot:
  mass: 9.58
  yaw_inertia: 0.17
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [[236.74, 0.0, -4.794], [0.0, 91.655, 0.0], [-4.794, 0.0, 136.596]]
  K2: [[41.078, 0.0, 43.611], [0.0, 121.531, 0.0], [43.611, 0.0, 61.833]]
  R:  [[79.432, 0.0, 68.217], [0.0, 225.359, 0.0], [68.217, 0.0, 84.842]]
trajectory:
  type: circle
  radius: 0.1
  angular_rate: 6
  heading: 0
