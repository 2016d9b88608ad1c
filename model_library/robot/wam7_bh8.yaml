# Barrett WAM 7-DoF with a wrist force-torque sensor and a BarrettHand BH8-282: the data behind the
# URDF (ait/robot/urdf.py) and the servo's kinematic model (ait/robot/kinematics.py).
#
# Conventions: SI units, angles in radians, joint order J1..J7. World frame = the WAM base frame:
# origin at the centre of the base mounting plate, x toward the table, z up. The arm's link frames
# are the standard (Spong) DH frames; DH frame 0 (the J1/J2 frame) sits arm.j1_height_m above the
# plate, frame 7 is the flange.
#
# Shapes are simple primitives (visual and collision), given in their link's frame: a box has its
# edges along the frame's axes, a cylinder its axis along one of them. A link's mass is spread
# uniformly over its shapes, which gives its centre of mass and inertia: APPROXIMATE (real links
# are not uniform solids). Masses are from reference/FACTS.md (libbarrett, Sept 2008).

base:                         # world frame; fixed, its inertia never matters
  mass_kg: 10.0
  shapes:
    - {cylinder_m: [0.1, 0.18], axis: z, center_m: [0.0, 0.0, 0.09]}

arm:
  j1_height_m: 0.346          # DH frame 0 above the mounting plate (public WAM URDFs)
  dh:                         # per joint: [a_m, alpha_rad, d_m] (WAM manual Table 5)
    - [0.0,    -1.5707963267948966, 0.0]
    - [0.0,     1.5707963267948966, 0.0]
    - [0.045,  -1.5707963267948966, 0.55]
    - [-0.045,  1.5707963267948966, 0.0]
    - [0.0,    -1.5707963267948966, 0.3]
    - [0.0,     1.5707963267948966, 0.0]
    - [0.0,     0.0,                0.06]
  # Manual Table 6, except J4's upper limit: the manual's 3.1 is its 180 deg rounded, and the
  # home pose (J4 = 3.14, folded against the stop) must lie inside the range.
  position_limits_rad: [[-2.6, 2.6], [-2.0, 2.0], [-2.8, 2.8], [-0.9, 3.14], [-4.76, 1.24], [-1.6, 1.6], [-3.0, 3.0]]
  velocity_limits_rad_s: [0.75, 0.75, 2.0, 2.0, 2.5, 2.5, 2.5]
  # libbarrett's control_signal_limit: the limit of the joint controller's own output; libbarrett
  # adds gravity compensation on top of it, so the motors must deliver more (J2 alone needs up to
  # 39 N m to hold the arm out over the table).
  pid_torque_limits_n_m: [25.0, 20.0, 15.0, 15.0, 5.0, 5.0, 5.0]
  # What the motors apply at most (the emulator clips commands to it, the URDF's effort): the
  # controller's share plus the largest gravity load over the joint ranges with a 1 kg payload,
  # rounded up. An estimate: Barrett's peak joint torques are not in the references.
  motor_torque_limits_n_m: [30.0, 60.0, 30.0, 30.0, 10.0, 10.0, 6.0]
  # Each motor's inertia as the joint feels it through its drive (rotor and gears times the ratio
  # squared; Barrett, WAM Inertial Specifications AC-02). It is most of what the wrist's joints
  # move: J7's link and the hand turn with about 3e-4 kg m^2 about J7, its drive as much again.
  rotor_inertia_kg_m2: [0.205190, 0.094428, 0.094428, 0.034628, 0.001584, 0.001641, 0.000318]
  home_rad: [0.0, -1.9, 0.0, 3.14, 0.0, 0.0, 0.0]
  neutral_rad: [0.0, 0.5, 0.0, 2.0, 0.0, 0.64, 0.0]   # grasp frame at (0.52, 0, 0.40), palm down
  links:                      # link i in DH frame i
    - mass_kg: 10.768         # shoulder housing, below the J1/J2 origin (J1 axis is -y1)
      shapes: [{cylinder_m: [0.09, 0.2], axis: y, center_m: [0.0, 0.07, 0.0]}]
    - mass_kg: 3.875          # shoulder pitch drum on the J2 axis (y2)
      shapes: [{cylinder_m: [0.08, 0.16], axis: y, center_m: [0.0, 0.0, 0.0]}]
    - mass_kg: 1.802          # upper arm along the J3 axis: x3 = -a3, from the elbow (y3 = 0) up
      shapes: [{cylinder_m: [0.045, 0.45], axis: y, center_m: [-0.045, 0.3, 0.0]}]
    - mass_kg: 2.173          # forearm along z4, toward the wrist at z4 = d5
      shapes: [{cylinder_m: [0.04, 0.22], axis: z, center_m: [0.0, 0.0, 0.14]}]
    - mass_kg: 0.357          # wrist housing, coaxial with the forearm (+y5 points back to the elbow)
      shapes: [{cylinder_m: [0.04, 0.05], axis: y, center_m: [0.0, 0.025, 0.0]}]
    - mass_kg: 0.409          # wrist pitch drum on the J6 axis (y6)
      shapes: [{cylinder_m: [0.04, 0.08], axis: y, center_m: [0.0, 0.0, 0.0]}]
    - mass_kg: 0.075          # wrist twist, between the wrist centre (z7 = -d7) and the flange
      shapes: [{cylinder_m: [0.035, 0.03], axis: z, center_m: [0.0, 0.0, -0.015]}]

ft_sensor:                    # on the flange (DH frame 7); its frame: at its centre, flange axes
  mass_kg: 0.15
  radius_m: 0.04
  thickness_m: 0.012

hand:
  # Hand frame: on the sensor's tool face, rotated mount_yaw_rad about z (as public descriptions
  # mount it); z out of the palm, y toward F3 (the fixed thumb), F1 at -x, F2 at +x.
  mount_yaw_rad: 1.5707963267948966
  grasp_height_m: 0.12        # grasp frame: the hand frame moved this far along z
  palm:                       # total hand (palm and fingers) about 1.2 kg
    mass_kg: 0.61
    shapes:
      - {cylinder_m: [0.045, 0.042], axis: z, center_m: [0.0, 0.0, 0.021]}  # wrist
      - {box_m: [0.046, 0.076, 0.012], center_m: [0.0, 0.0, 0.048]}         # palm, long side F3 to F1/F2
  fingers:                    # F1, F2, F3
    # spread axis on the palm; direction of the knuckle (inner joint) from it at zero spread,
    # about the palm z from x; spread direction about the palm z (0: no spread, the thumb).
    - {spread_axis_xy_m: [-0.025, 0.0], knuckle_yaw_rad: -1.5707963267948966, spread_sign: -1}
    - {spread_axis_xy_m: [0.025, 0.0],  knuckle_yaw_rad: -1.5707963267948966, spread_sign: 1}
    - {spread_axis_xy_m: [0.0, 0.0],    knuckle_yaw_rad: 1.5707963267948966,  spread_sign: 0}
  finger:                     # shared by the three fingers (Barrett's kinematics: A1, A2, A3, Dw)
    # All three inner-joint axes at one height; FACTS lists F3 at 0.048, a value not reconciled
    # with Barrett's single Dw, so the thumb is put level with F1 and F2.
    knuckle_height_m: 0.075   # inner joint axes above the hand frame (Dw, about 76 mm)
    knuckle_radius_m: 0.05    # inner joint axis from the spread axis (A1)
    inner_length_m: 0.07      # inner (proximal) link, joint to joint (A2)
    outer_length_m: 0.05      # outer (distal) link, joint to tip (A3)
    outer_prebend_rad: 0.7330382858376184   # fixed 42 deg bend of the outer link toward the palm
    width_m: 0.02             # finger links along their joint axes
    thickness_m: 0.015        # finger links across, pad face toward the palm centre
    knuckle_box_m: [0.03, 0.02, 0.03]       # radial, tangential, vertical; centred on the inner axis
    knuckle_mass_kg: 0.06
    inner_mass_kg: 0.08
    outer_mass_kg: 0.056
    # The links' rubber skin (the tactile pads'): a few mm of rubber over about 1 cm^2 (E ~ 2 MPa)
    # is 3e4-7e4 N/m; damped about critically for a link's mass. A rigid contact stops a closing
    # finger within one 2 ms physics step, a 20-160 N spike that kicked the light wrist past its
    # speed limits and flicked small objects out of the grasp.
    pad_stiffness_n_m: 60000.0
    pad_damping_n_s_m: 200.0
  # Velocities and efforts are estimates: about 1 s to close, a few N at the fingertip.
  spread: {lower_rad: 0.0, upper_rad: 3.141592653589793, velocity_rad_s: 2.0, effort_n_m: 1.0}
  inner:  {lower_rad: 0.0, upper_rad: 2.443, velocity_rad_s: 2.4, effort_n_m: 2.0}
  outer:  {lower_rad: 0.0, upper_rad: 0.838, velocity_rad_s: 0.8, effort_n_m: 0.7}
  outer_per_inner: 0.3333333333333333   # outer follows inner at 125:375 until the TorqueSwitch slips
