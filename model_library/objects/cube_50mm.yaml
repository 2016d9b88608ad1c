extends: _cube
description: ARAT wooden cube, 5 cm (hardwood, 650 kg/m^3)
geometry:
  - {shape: box, size_m: [0.05, 0.05, 0.05]}
mass_kg: 0.08125
grasps:
  - {name: top, preshape: {f1_rad: 0.6, f2_rad: 0.6, f3_rad: 0.6, spread_rad: 0.0}, squeeze: 0.4}
