# written by `failatlas sweep --task sort_cylinders_into_trays --seeds 2` (break rate >= 0.5)
task: sort_cylinders_into_trays
failures:
- type: grasp
  keyframes: [1, 7]
- type: slip
  keyframes: [2, 3, 8, 9]
- type: translation_x
  keyframes: [1, 7, 10]
- type: translation_y
  keyframes: [1, 4, 7, 10]
- type: translation_z
  keyframes: [1, 7]
- type: rotation_x
  keyframes: [1, 7]
- type: rotation_y
  keyframes: [4, 7]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [6, 7]
- type: wrong_object
  original: green_cylinder
  alternatives: [yellow_cylinder]
- type: wrong_object
  original: yellow_cylinder
  alternatives: [green_cylinder]
