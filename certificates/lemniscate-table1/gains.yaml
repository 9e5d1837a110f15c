# Table 1 gains on the Gerono lemniscate of size 0.8 m at 0.7 rad/s with tangent heading: the
# yaw rate varies along the path, so a single quadratic V certifies only about 0.043 1/s of the
# true (Floquet) 0.15328 1/s, and the periodic V = eᵀP(t)e is needed (docs/methods/periodic.md).
name: lemniscate-table1
robot:
  mass: 9.58
  yaw_inertia: 0.17       # not given in the paper; docs/paper-errata.md#table-1 uses 0.17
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
