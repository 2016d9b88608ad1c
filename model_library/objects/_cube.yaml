# Shared by the ARAT wooden cubes; each size adds its geometry, its mass and the preshape and squeeze
# that suit it. The frame is the cube's centre, so one set of grasps serves every size: top-down,
# from all four sides, since perception cannot tell the faces of a cube apart. No side grasps: with
# the palm turned sideways at a cube's middle (1 to 5 cm up), the lower fingers would meet the table.
center_of_mass_m: [0.0, 0.0, 0.0]
friction: {lateral: 0.5, rolling: 0.001, spinning: 0.001}
restitution: 0.2
rgba: [0.80, 0.62, 0.40, 1.0]
fixed: false
symmetry: {yaw_period_rad: 1.5707963, any_face_up: true}
grasps:
  - &top
    name: top
    # the grasp frame 3 cm above the centre, the palm 7.5 cm: the middle of the heights (0 to 4 cm,
    # preshape up to 1 rad) at which the emulated hand held a 5 cm cube through a 15 cm lift from
    # every side, 4 mm off centre (tests/services/emulator/test_grasp.py holds it so)
    position_m: [0.0, 0.0, 0.03]
    orientation: [1.0, 0.0, 0.0, 0.0]  # palm down, fingers closing along y
    approach: [0.0, 0.0, -1.0]
    yaw_copies: 4
    launch_distance_m: 0.15
    cone: {half_angle_rad: 0.5, radius_m: 0.05}  # a hand 5 cm off the grasp is still caught
compliance:
  grasp: {reference_force_n: [0.0, 0.0, 0.0], deadband_n: 4.0, gain_scale: 1.0}
