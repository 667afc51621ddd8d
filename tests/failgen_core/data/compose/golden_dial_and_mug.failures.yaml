# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: golden_dial_and_mug
failures:
- type: grasp
  keyframes: [1, 6]
- type: slip
  keyframes: [2, 7, 8]
- type: translation_x
  keyframes: &id001 [1, 2, 3, 6, 9]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 2, 3, 6, 9]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 2, 3, 6, 9]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [5, 6]
  - [8, 9]
- type: wrong_object
  original: green_mug
  alternatives: [green_ring]
