# Box and Blocks as the paper adapts it: carry the 7.5 cm block over the partition as often as
# possible in two minutes; after each transfer it is put back on the left.
extends: empty
robot_start: neutral
instances:
  - {name: partition, type: partition, on_table_m: [0.5, -0.2]}
  - {name: block, type: cube_75mm, on_table_m: [0.5, 0.05]}
