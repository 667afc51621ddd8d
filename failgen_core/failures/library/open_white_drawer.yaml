# written by `failatlas sweep --task open_white_drawer --seeds 2` (break rate >= 0.5)
task: open_white_drawer
failures:
- type: grasp
  keyframes: [1]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: rotation_z
  keyframes: [1, 2]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
