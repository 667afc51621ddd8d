# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: close_half_open_door
failures:
- type: translation_x
  keyframes: &id001 [2, 3, 4]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [2, 3, 4]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [2, 3, 4]
- type: wrong_sequence
  pairs:
  - [1, 2]
  - [2, 3]
  - [3, 4]
