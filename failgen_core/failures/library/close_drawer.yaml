# written by `failatlas sweep --task close_drawer --seeds 3` (break rate >= 0.34)
task: close_drawer
failures:
- type: translation_y
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [2, 3]
