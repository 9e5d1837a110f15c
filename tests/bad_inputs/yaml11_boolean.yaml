# YAML 1.1 wrote booleans as yes/no; in YAML 1.2 yes is text
# expect: yaml11_boolean.yaml:17:13: trajectory.periodic: |must be true or false, got text (allowed: true or false)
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
  file: bad_content.csv
  periodic: yes
