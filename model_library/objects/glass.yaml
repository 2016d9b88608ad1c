extends: _pourable
description: A drinking glass (tumbler, 70 mm across, 120 mm tall), half full; slippery and fragile
geometry:
  - {shape: cylinder, radius_m: 0.035, length_m: 0.12}
mass_kg: 0.35
friction: {lateral: 0.3, rolling: 0.001, spinning: 0.001}
restitution: 0.05
rgba: [0.75, 0.88, 0.95, 0.45]
grasps:
  - name: side
    position_m: [0.0, 0.0, -0.01]
    preshape: {f1_rad: 0.45, f2_rad: 0.45, f3_rad: 0.45, spread_rad: 0.0}
    squeeze: 0.45
affordances:
  pour: {position_m: [0.0, 0.055, 0.12], tilt_angle_rad: 2.0}
compliance:
  grasp: {deadband_n: 3.0}  # yield earlier: glass
