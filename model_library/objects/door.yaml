description: >-
  A table-top door (paper, Door Opening): a wooden frame fixed to the table, a panel hinged on its
  right (-y) post that opens toward the robot, and a lever handle that turns down on the robot's
  side. The frame faces -x, toward the robot.
geometry:
  - {shape: box, size_m: [0.04, 0.04, 0.64], position_m: [0.0275, 0.22, 0.0]}  # left post
  - {shape: box, size_m: [0.04, 0.04, 0.64], position_m: [0.0275, -0.22, 0.0]}  # right post
  - {shape: box, size_m: [0.04, 0.4, 0.04], position_m: [0.0275, 0.0, 0.3]}  # lintel
mass_kg: 1.75
center_of_mass_m: [0.0275, 0.0, 0.0714]
friction: {lateral: 0.5, rolling: 0.001, spinning: 0.001}
restitution: 0.1
rgba: [0.60, 0.45, 0.30, 1.0]
fixed: true
symmetry: {yaw_period_rad: 6.2831853, any_face_up: false}
links:
  - name: panel
    parent: base
    hinge:  # on the right post's inner edge, robot side; opens toward the robot
      origin_m: [0.0175, -0.2, 0.0]
      axis: [0.0, 0.0, 1.0]
      lower_rad: 0.0
      upper_rad: 1.5708
      friction_n_m: 0.5
    mass_kg: 2.76
    center_of_mass_m: [0.0275, 0.0, -0.02]
    geometry:
      - {shape: box, size_m: [0.02, 0.39, 0.59], position_m: [0.0275, 0.0, -0.02]}
  - name: lever
    parent: panel
    hinge:  # on the panel's robot side; turning it pushes the handle down
      origin_m: [0.0175, 0.14, 0.0]
      axis: [1.0, 0.0, 0.0]
      lower_rad: 0.0
      upper_rad: 0.8
      friction_n_m: 0.2
    mass_kg: 0.12
    center_of_mass_m: [-0.03, 0.11, 0.0]
    geometry:
      - shape: cylinder  # spindle, out of the panel toward the robot
        radius_m: 0.008
        length_m: 0.05
        position_m: [-0.0075, 0.14, 0.0]
        orientation: [0.0, 0.7071068, 0.0, 0.7071068]
      - {shape: box, size_m: [0.015, 0.11, 0.02], position_m: [-0.04, 0.095, 0.0]}  # handle, toward the hinge
grasps:
  - name: lever
    link: lever
    position_m: [-0.04, 0.08, 0.0]
    orientation: [0.5, 0.5, 0.5, 0.5]  # palm facing +x, F1 and F2 under the handle, F3 on top
    approach: [1.0, 0.0, 0.0]
    launch_distance_m: 0.15
    cone: {half_angle_rad: 0.35, radius_m: 0.02}
    preshape: {f1_rad: 0.9, f2_rad: 0.9, f3_rad: 0.9, spread_rad: 0.0}
    squeeze: 0.6
compliance:
  door_lever: {reference_force_n: [0.0, 0.0, -10.0], deadband_n: 6.0, gain_scale: 0.5}  # push the handle down
  door_swing: {reference_force_n: [0.0, 0.0, 0.0], deadband_n: 8.0, gain_scale: 1.5}  # follow the hinge's arc
