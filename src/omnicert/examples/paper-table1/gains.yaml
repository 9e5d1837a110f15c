# The paper's Section 4 case: Table 1 gains on the circle of radius 0.5 m centred at the
# origin, heading tangent, starting at x1d(0) = (0.5, 0, pi/2), from the paper's initial state.
# It states exactly the paper's claim: no torque limit and no required decay rate.
name: paper-table1
robot:
  mass: 9.58              # M_p [kg]
  yaw_inertia: 0.17       # I_p [kg m^2]; NOT in the paper; docs/paper-errata.md#table-1 uses 0.17
  wheel_inertia: 0.52     # I_phi [kg m^2], the paper's I_r
  wheel_radius: 0.03812   # r [m]
  wheel_distance: 0.1877  # L [m], centre to wheel
  wheel_angle_deg: 30     # delta; the model's D is constant only at 30
gains:                    # Table 1
  K1: [200, 200, 200]
  K2: [200, 200, 100]
  R:  [200, 200, 30]
trajectory:
  type: circle
  radius: 0.5
  center: [0, 0]
  angular_rate: 0.5       # [rad/s]; the paper does not give it (docs/paper-errata.md#not-given)
  heading: tangent        # phi*(t) = w t + pi/2
initial_state:            # the paper's Section 4 values
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
requirements:
  min_decay_rate: 0.0
