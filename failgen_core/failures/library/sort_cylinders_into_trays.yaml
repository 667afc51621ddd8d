# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: sort_cylinders_into_trays
failures:
- type: grasp
  keyframes: [1, 7]
- type: slip
  keyframes: [2, 3, 8, 9]
- type: translation_x
  keyframes: &id001 [1, 4, 7, 10]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 4, 7, 10]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 4, 7, 10]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
  - [6, 7]
  - [9, 10]
- type: wrong_object
  original: green_cylinder
  alternatives: [yellow_cylinder]
- type: wrong_object
  original: yellow_cylinder
  alternatives: [green_cylinder]
