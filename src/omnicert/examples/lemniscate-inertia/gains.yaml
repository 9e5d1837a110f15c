# The Table 1 lemniscate (certificates/lemniscate-table1) driving robots whose wheel inertia
# I_phi is known to +-15 % only: the controller keeps the nominal 0.52 kg m^2.  The heading
# channel is decoupled (Table 1 gains are diagonal), so the ultimate bound is proved by the
# heading cascade (docs/methods/robust.md).
name: lemniscate-inertia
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
plant:
  wheel_inertia: {rel: 0.15}   # I_phi = 0.52 kg m^2 +- 15 %
