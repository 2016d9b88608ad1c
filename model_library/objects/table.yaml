description: >-
  The table in front of the robot, its top the z = 0 plane, spanning x 0.2 .. 1.0 m and
  y -0.9 .. 0.4 m. Its friction and restitution are 1 because PyBullet multiplies the coefficients
  of the two bodies in contact: an object slides and bounces on the table by its own coefficients.
geometry:
  - {shape: box, size_m: [0.8, 1.3, 0.04]}
mass_kg: 30.0
center_of_mass_m: [0.0, 0.0, 0.0]
friction: {lateral: 1.0, rolling: 0.0, spinning: 0.0}
restitution: 1.0
rgba: [0.86, 0.86, 0.82, 1.0]
fixed: true
symmetry: {yaw_period_rad: 3.1415926, any_face_up: false}
compliance:
  free: {reference_force_n: [0.0, 0.0, 0.0], deadband_n: 5.0, gain_scale: 1.0}  # moving over the table
