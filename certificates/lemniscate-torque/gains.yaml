# The Table 1 lemniscate of certificates/lemniscate-table1 with a wheel-torque limit of 20 N m:
# a single quadratic V certifies only about 0.043 1/s of the true (Floquet) 0.15328 1/s, so the
# periodic V = eᵀP(t)e is needed, and it must also prove a torque bound over its region Ω(t)
# within the limit (docs/methods/periodic.md#torque-bound).  On the reference the
# simulated peak is 14.56 N m (wheel 3): the bound is mostly the feed-forward.
name: lemniscate-torque
robot:
  mass: 9.58
  yaw_inertia: 0.17       # not given in the paper (docs/paper-errata.md)
  wheel_inertia: 0.52
  wheel_radius: 0.03812
  wheel_distance: 0.1877
gains:
  K1: [200, 200, 200]
  K2: [200, 200, 100]
  R:  [200, 200, 30]
trajectory:
  type: lemniscate
  size: 0.8
  angular_rate: 0.7
  heading: tangent
limits:
  wheel_torque: 20        # [N m]
