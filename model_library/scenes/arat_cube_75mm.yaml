extends: _arat
instances:
  - {name: cube_75mm, type: cube_75mm, on_table_m: [0.5, 0.1]}
