# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: put_green_l_block_on_plate
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: &id001 [1, 4]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 4]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 4]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
- type: wrong_object
  original: green_l
  alternatives: [green_bar]
