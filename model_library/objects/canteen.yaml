extends: _pourable
description: A full 0.5 l water canteen (aluminium bottle, 80 mm across, 200 mm tall with its spout)
geometry:
  - {shape: cylinder, radius_m: 0.04, length_m: 0.18, position_m: [0.0, 0.0, -0.01]}
  - {shape: cylinder, radius_m: 0.015, length_m: 0.02, position_m: [0.0, 0.0, 0.09]}  # spout
mass_kg: 0.65
center_of_mass_m: [0.0, 0.0, -0.012]
friction: {lateral: 0.5, rolling: 0.001, spinning: 0.001}
restitution: 0.1
rgba: [0.36, 0.42, 0.26, 1.0]
grasps:
  - name: side
    position_m: [0.0, 0.0, -0.02]
    preshape: {f1_rad: 0.4, f2_rad: 0.4, f3_rad: 0.4, spread_rad: 0.0}
    squeeze: 0.7
affordances:
  pour: {position_m: [0.0, 0.045, 0.15], tilt_angle_rad: 2.2}
