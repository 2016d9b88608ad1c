# Shared by the round containers the assist helps pour from (paper, Pouring). Each is grasped around
# its side from any of eight directions, and pours by tilting about its x axis, top toward -y: so it
# starts on the +y side of the opening it pours into. Each container adds its geometry, mass,
# material, the height of its grasp, and where its pour starts.
center_of_mass_m: [0.0, 0.0, 0.0]
fixed: false
symmetry: {yaw_period_rad: 0.0, any_face_up: false}
grasps:
  - name: side
    orientation: [0.0, 0.7071068, 0.0, 0.7071068]  # palm facing +x, closing along y: F1, F2 stacked
    approach: [1.0, 0.0, 0.0]
    yaw_copies: 8
    launch_distance_m: 0.15
    cone: {half_angle_rad: 0.45, radius_m: 0.025}
affordances:
  pour: {orientation: [0.0, 0.0, 0.0, 1.0], tilt_axis: [1.0, 0.0, 0.0]}
compliance:
  grasp: {reference_force_n: [0.0, 0.0, 0.0], deadband_n: 4.0, gain_scale: 1.0}
  pour: {reference_force_n: [0.0, 0.0, 0.0], deadband_n: 3.0, gain_scale: 0.5}  # hold the tilt steady
