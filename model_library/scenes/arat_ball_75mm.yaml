extends: _arat
instances:
  - {name: ball_75mm, type: ball_75mm, on_table_m: [0.5, 0.1]}
