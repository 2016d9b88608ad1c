description: >-
  Box and Blocks partition: a 15.2 cm high wooden wall across the workspace that a carried block
  must clear
geometry:
  - {shape: box, size_m: [0.6, 0.01, 0.152]}
mass_kg: 0.593
center_of_mass_m: [0.0, 0.0, 0.0]
friction: {lateral: 0.5, rolling: 0.001, spinning: 0.001}
restitution: 0.2
rgba: [0.80, 0.62, 0.40, 1.0]
fixed: true
symmetry: {yaw_period_rad: 3.1415926, any_face_up: false}
