# an absolute waypoints path
# expect: csv_absolute_path.yaml:16:9: trajectory.file: |is an absolute path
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
  file: /etc/hostname
