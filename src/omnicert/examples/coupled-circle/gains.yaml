# Full symmetric gains that couple x and φ, on a circle of radius 2.0 m at 0.3 rad/s with a constant
# heading: some frozen-time linearisation is unstable (max Re λ = +0.0510 1/s), so no common quadratic
# Lyapunov function exists, yet the time-varying linearisation decays (Floquet rate 0.06273 1/s).  Only the
# periodic V = eᵀP(t)e certifies it (docs/methods/periodic.md).  Found by a random search over coupled gains.
name: coupled-circle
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
  radius: 2.0
  angular_rate: 0.3
  heading: 0
