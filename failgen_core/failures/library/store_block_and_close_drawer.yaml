# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: store_block_and_close_drawer
failures:
- type: grasp
  keyframes: [1, 5]
- type: slip
  keyframes: [6, 7]
- type: translation_x
  keyframes: &id001 [1, 2, 5, 8, 11, 12]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 2, 5, 8, 11, 12]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 2, 5, 8, 11, 12]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [4, 5]
  - [7, 8]
  - [10, 11]
  - [11, 12]
