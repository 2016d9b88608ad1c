extends: _cube
description: ARAT wooden cube, 2.5 cm (hardwood, 650 kg/m^3)
geometry:
  - {shape: box, size_m: [0.025, 0.025, 0.025]}
mass_kg: 0.01016
grasps:
  # the grasp frame 1.5 cm above the centre, not the other cubes' 3: only from that low did the
  # emulated hand's fingertips close below the cube's top edge and hold it through a lift (preshapes
  # 0.2-0.4 rad; at 2-3 cm they pushed it or closed over it); the preshape leaves the fingertips
  # about 5 mm above the table there, so a compliant arm is not stopped short by them
  - {name: top, position_m: [0.0, 0.0, 0.015], preshape: {f1_rad: 0.3, f2_rad: 0.3, f3_rad: 0.3, spread_rad: 0.0},
     squeeze: 0.3}
