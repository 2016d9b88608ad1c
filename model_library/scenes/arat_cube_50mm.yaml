extends: _arat
instances:
  - {name: cube_50mm, type: cube_50mm, on_table_m: [0.5, 0.1]}
