# written by `failatlas sweep --task stack_three_colour_tower --seeds 2` (break rate >= 0.5)
task: stack_three_colour_tower
failures:
- type: grasp
  keyframes: [1, 7]
- type: slip
  keyframes: [2, 8, 9]
- type: translation_x
  keyframes: [1, 4, 7, 10]
- type: translation_y
  keyframes: [1, 4, 7, 10]
- type: translation_z
  keyframes: [1, 7]
- type: rotation_x
  keyframes: [1, 4, 7, 10]
- type: rotation_y
  keyframes: [1, 4, 10]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [6, 7]
- type: wrong_object
  original: yellow_block
  alternatives: [brown_block]
- type: wrong_object
  original: cyan_block
  alternatives: [brown_block, yellow_block]
