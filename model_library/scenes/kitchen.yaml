# Pouring (paper, Extensions): a can and a glass to pour from, and the bowl to pour into.
extends: empty
robot_start: neutral
instances:
  - {name: can, type: soda_can, on_table_m: [0.45, 0.1]}
  - {name: glass, type: glass, on_table_m: [0.45, -0.1]}
  - {name: bowl, type: bowl, on_table_m: [0.6, -0.35]}
