extends: _arat
instances:
  - {name: cube_25mm, type: cube_25mm, on_table_m: [0.5, 0.1]}
