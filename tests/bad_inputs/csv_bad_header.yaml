# a CSV without the t,x,y,phi header
# expect: bad_header.csv:1:1: header: |exactly t,x,y,phi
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
  file: bad_header.csv
