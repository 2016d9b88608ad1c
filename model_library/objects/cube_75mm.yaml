extends: _cube
description: ARAT wooden cube, 7.5 cm (hardwood, 650 kg/m^3); also the Box and Blocks block
geometry:
  - {shape: box, size_m: [0.075, 0.075, 0.075]}
mass_kg: 0.2742
grasps:
  - {name: top, preshape: {f1_rad: 0.4, f2_rad: 0.4, f3_rad: 0.4, spread_rad: 0.0}, squeeze: 0.5}
