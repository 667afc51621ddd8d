# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: close_white_drawer
failures:
- type: translation_x
  keyframes: &id001 [1, 2]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 2]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 2]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
