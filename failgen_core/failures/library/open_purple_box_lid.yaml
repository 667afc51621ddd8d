# written by `failatlas sweep --task open_purple_box_lid --seeds 2` (break rate >= 0.5)
task: open_purple_box_lid
failures:
- type: grasp
  keyframes: [1]
- type: translation_x
  keyframes: [1, 3]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1, 3]
- type: rotation_x
  keyframes: [1, 2, 3]
- type: rotation_y
  keyframes: [1]
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [2, 3]
