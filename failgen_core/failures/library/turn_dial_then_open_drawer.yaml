# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: turn_dial_then_open_drawer
failures:
- type: grasp
  keyframes: [1, 6]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: &id001 [1, 2, 3, 6, 7]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 2, 3, 6, 7]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 2, 3, 6, 7]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [5, 6]
  - [6, 7]
