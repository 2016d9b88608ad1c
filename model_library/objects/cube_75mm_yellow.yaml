extends: cube_75mm
description: The 7.5 cm wooden cube painted yellow, told apart by colour in the multi-object trials
rgba: [0.95, 0.80, 0.10, 1.0]
