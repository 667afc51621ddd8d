# written by `failatlas sweep --task close_half_open_drawer --seeds 2` (break rate >= 0.5)
task: close_half_open_drawer
failures:
- type: translation_z
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
