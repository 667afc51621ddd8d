# written by `failatlas sweep --task sort_blocks_by_colour --seeds 2` (break rate >= 0.5)
task: sort_blocks_by_colour
failures:
- type: grasp
  keyframes: [1, 7]
- type: slip
  keyframes: [2, 3, 8, 9]
- type: translation_x
  keyframes: [1, 4, 7]
- type: translation_y
  keyframes: [1, 7]
- type: translation_z
  keyframes: [1, 7]
- type: rotation_x
  keyframes: [1, 7]
- type: rotation_y
  keyframes: [1, 4, 7, 10]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [6, 7]
- type: wrong_object
  original: orange_block
  alternatives: [purple_block]
- type: wrong_object
  original: purple_block
  alternatives: [orange_block]
