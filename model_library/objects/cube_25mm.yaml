extends: _cube
description: ARAT wooden cube, 2.5 cm (hardwood, 650 kg/m^3)
geometry:
  - {shape: box, size_m: [0.025, 0.025, 0.025]}
mass_kg: 0.01016
grasps:
  - {name: top, preshape: {f1_rad: 0.8, f2_rad: 0.8, f3_rad: 0.8, spread_rad: 0.0}, squeeze: 0.3}
