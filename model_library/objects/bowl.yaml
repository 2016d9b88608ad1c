description: >-
  A ceramic bowl, 17 cm across and 7 cm deep, that the containers are poured into. It is concave,
  so it is made of a base disc and a ring of twelve slabs leaning out by 26.6 degrees.
geometry:
  - {shape: cylinder, radius_m: 0.052, length_m: 0.008, position_m: [0.0, 0.0, -0.0321]}
  - shape: box  # one wall slab, 5 cm from the axis at the bottom and 8.5 cm at the rim
    size_m: [0.005, 0.045, 0.0783]
    position_m: [0.0675, 0.0, 0.0]
    orientation: [0.0, 0.2297529, 0.0, 0.9732490]
    yaw_copies: 12
mass_kg: 0.35
center_of_mass_m: [0.0, 0.0, -0.0076]
friction: {lateral: 0.6, rolling: 0.001, spinning: 0.001}
restitution: 0.1
rgba: [0.93, 0.93, 0.88, 1.0]
fixed: false
symmetry: {yaw_period_rad: 0.0, any_face_up: false}
affordances:
  fill: {opening_m: [0.0, 0.0, 0.035], radius_m: 0.08}
