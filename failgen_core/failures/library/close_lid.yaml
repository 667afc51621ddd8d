# written by `failatlas sweep --task close_lid --seeds 3` (break rate >= 0.34)
task: close_lid
failures:
- type: translation_x
  keyframes: [0]
- type: rotation_x
  keyframes: [0]
- type: rotation_z
  keyframes: [0]
- type: wrong_sequence
  pairs:
  - [0, 1]
