extends: _pourable
description: A full 355 ml soda can (aluminium, 66 mm across, 122 mm tall)
geometry:
  - {shape: cylinder, radius_m: 0.033, length_m: 0.122}
mass_kg: 0.37
friction: {lateral: 0.4, rolling: 0.001, spinning: 0.001}
restitution: 0.1
rgba: [0.80, 0.10, 0.12, 1.0]
grasps:
  - name: side
    position_m: [0.0, 0.0, -0.01]
    preshape: {f1_rad: 0.5, f2_rad: 0.5, f3_rad: 0.5, spread_rad: 0.0}
    squeeze: 0.6
affordances:
  pour: {position_m: [0.0, 0.05, 0.12], tilt_angle_rad: 1.9}
