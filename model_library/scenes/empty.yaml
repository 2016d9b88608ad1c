# The bare table; every other scene builds on it.
robot_start: home
instances:
  - {name: table, type: table, position_m: [0.6, -0.25, -0.02]}
