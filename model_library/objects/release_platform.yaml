description: >-
  ARAT release platform: a clear acrylic box (25 x 25 x 10 cm), upside down; objects are
  released on top of it
geometry:
  - {shape: box, size_m: [0.25, 0.25, 0.1]}
mass_kg: 0.58
center_of_mass_m: [0.0, 0.0, 0.0]
friction: {lateral: 0.5, rolling: 0.001, spinning: 0.001}
restitution: 0.3
rgba: [0.85, 0.92, 1.0, 0.35]
fixed: true
symmetry: {yaw_period_rad: 1.5707963, any_face_up: false}
