# A scripted reach: out over the table, down, close the hand, lift, back; then it starts over.
# Each segment is held for duration_s: velocity_m_s in the world frame (x toward the table, z up),
# grasp in -1..1 (> 0 closes). Loaded by `ait run teleop --set script_path=teleop/reach_and_grasp.yaml`.
- {duration_s: 2.0, velocity_m_s: [0.10, 0.0, 0.0], grasp: -0.5}
- {duration_s: 1.5, velocity_m_s: [0.0, 0.0, -0.08], grasp: 0.0}
- {duration_s: 1.0, velocity_m_s: [0.0, 0.0, 0.0], grasp: 1.0}
- {duration_s: 1.5, velocity_m_s: [0.0, 0.0, 0.08], grasp: 0.0}
- {duration_s: 2.0, velocity_m_s: [-0.10, 0.0, 0.0], grasp: 0.0}
- {duration_s: 1.0, velocity_m_s: [0.0, 0.0, 0.0], grasp: -1.0}
