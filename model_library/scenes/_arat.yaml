# Shared by the ARAT scenes (paper, Action Research Arm Test): each adds its object on the left of
# the workspace, to be carried onto the raised platform on the right.
extends: empty
robot_start: neutral
instances:
  - {name: platform, type: release_platform, on_table_m: [0.5, -0.5]}
