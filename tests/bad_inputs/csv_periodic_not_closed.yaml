# periodic: true but the path does not close
# expect: open_path.csv:4:1: |last row does not repeat the first
name: bad-case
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
  type: waypoints
  file: open_path.csv
  periodic: true
