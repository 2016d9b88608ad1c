extends: _arat
instances:
  - {name: cube_100mm, type: cube_100mm, on_table_m: [0.5, 0.1]}
