# Two 7.5 cm blocks 20 cm apart (the paper: 10 to 31 cm); the subject is told which one to lift.
extends: empty
robot_start: neutral
instances:
  - {name: block_yellow, type: cube_75mm_yellow, on_table_m: [0.5, 0.1]}
  - {name: block_wood, type: cube_75mm, on_table_m: [0.5, -0.1]}
