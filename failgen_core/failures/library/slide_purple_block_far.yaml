# written by `failatlas sweep --task slide_purple_block_far --seeds 2` (break rate >= 0.5)
task: slide_purple_block_far
failures:
- type: translation_x
  keyframes: [1, 2]
- type: translation_y
  keyframes: [1, 2]
- type: translation_z
  keyframes: [1, 2]
- type: rotation_x
  keyframes: [1, 2]
- type: rotation_y
  keyframes: [2]
- type: rotation_z
  keyframes: [1, 2]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
