extends: _cube
description: ARAT wooden cube, 10 cm (hardwood, 650 kg/m^3)
geometry:
  - {shape: box, size_m: [0.1, 0.1, 0.1]}
mass_kg: 0.65
grasps:
  - {name: top, preshape: {f1_rad: 0.2, f2_rad: 0.2, f3_rad: 0.2, spread_rad: 0.0}, squeeze: 0.6}
