# The paper's Section 4 case (certificates/paper-table1) driving a robot that carries a payload
# of up to 5 kg: the controller keeps the nominal model, the real mass lies in [9.58, 14.58] kg
# (docs/methods/robust.md).  The certificate holds the robust proofs (robust rate over the box,
# the invariant ellipsoids of the ultimate bound) beside the nominal LMI certificate.
name: paper-payload
robot:
  mass: 9.58              # M_p [kg]
  yaw_inertia: 0.17       # I_p [kg m^2]; NOT given in the paper (docs/paper-errata.md)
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
  angular_rate: 0.5       # [rad/s]; the paper does not give it (docs/paper-errata.md)
  heading: tangent        # phi*(t) = w t + pi/2
initial_state:            # the paper's Section 4 values
  pose: [0, 0, 1.5]
  velocity: [0, 0, 0]
requirements:
  min_decay_rate: 0.0
plant:
  mass: [9.58, 14.58]   # [kg]: up to 5 kg of payload
