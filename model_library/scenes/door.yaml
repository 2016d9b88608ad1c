# Door opening (paper, Extensions): grasp the lever, turn it, pull the door open toward the robot.
extends: empty
robot_start: neutral
instances:
  - {name: door, type: door, on_table_m: [0.75, -0.15]}
