description: ARAT ball, 7.5 cm, solid hardwood (650 kg/m^3); it rolls away when pushed
geometry:
  - {shape: sphere, radius_m: 0.0375}
mass_kg: 0.1436
center_of_mass_m: [0.0, 0.0, 0.0]
friction: {lateral: 0.5, rolling: 0.0001, spinning: 0.0001}
restitution: 0.4
rgba: [0.55, 0.33, 0.18, 1.0]
fixed: false
symmetry: {yaw_period_rad: 0.0, any_face_up: true}
grasps:
  - name: top  # no side grasp: palm sideways at the ball's middle, the lower fingers meet the table
    # 1 cm above the centre: closing from the centre, the fingertips met the table and pushed a
    # compliant arm up, so they closed on the upper half and squeezed the ball out; from 0-2 cm the
    # emulated hand held it through a lift
    position_m: [0.0, 0.0, 0.01]
    orientation: [1.0, 0.0, 0.0, 0.0]  # palm down
    approach: [0.0, 0.0, -1.0]
    yaw_copies: 4
    launch_distance_m: 0.15
    cone: {half_angle_rad: 0.5, radius_m: 0.025}
    # F1 and F2 side by side against F3: closing from a three-finger spread (120 degrees) squeezed the
    # ball out of the emulated hand at every preshape (0 to 0.4 rad) and height (0 to 2 cm) tried;
    # two against one held it through a 15 cm lift at all of them (tests/services/emulator/test_grasp.py)
    preshape: {f1_rad: 0.4, f2_rad: 0.4, f3_rad: 0.4, spread_rad: 0.0}
    squeeze: 0.5
compliance:
  grasp: {reference_force_n: [0.0, 0.0, 0.0], deadband_n: 3.0, gain_scale: 1.0}
