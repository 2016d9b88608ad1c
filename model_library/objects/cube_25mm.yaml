extends: _cube
description: ARAT wooden cube, 2.5 cm (hardwood, 650 kg/m^3)
geometry:
  - {shape: box, size_m: [0.025, 0.025, 0.025]}
mass_kg: 0.01016
grasps:
  # A pinch: F1 and F2 turned to face each other (spread pi/2) close on two faces, and the thumb
  # stays open. Side by side, F1 and F2 leave a 3 cm gap between their pads; closed against the
  # thumb, the cube slipped into it and was pushed out. The fingertips curl under the cube's lower
  # edges as they close and lift it a little. With the grasp frame 3-4 cm above the centre and the
  # preshape 0.6-0.7 rad, the emulated hand held it through a lift from 1 cm off centre either way
  # (tests/services/emulator/test_grasp.py); the preshape leaves the fingertips clear of the table.
  # From 1.5 to 2 cm off along the fingers, or across them, the cube squirted out when carried
  # (scripted in the emulator): the close waits until the hand is within 1 cm.
  - {name: top, position_m: [0.0, 0.0, 0.035], pinch: true, tolerance_m: 0.01,
     preshape: {f1_rad: 0.6, f2_rad: 0.6, f3_rad: 0.0, spread_rad: 1.5707963}, squeeze: 0.3}
