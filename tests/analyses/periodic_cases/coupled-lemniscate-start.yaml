# tests/analyses/periodic_cases/coupled-lemniscate.yaml with the robot released 1 mm and 0.001 rad off the
# reference (x*(0) = y*(0) = 0, φ*(0) = π/4, q̇*(0) = (0.56, 0.56, 0)): a region holding the initial error
# on the grid of the Floquet seed.
name: coupled-lemniscate-start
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
  type: lemniscate
  size: 0.8
  angular_rate: 0.7
  heading: tangent
initial_state:
  pose: [0.001, 0.0, 0.786398]
  velocity: [0.56, 0.56, 0]
