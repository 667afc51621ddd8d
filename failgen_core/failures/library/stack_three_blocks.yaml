# written by `failatlas sweep --task stack_three_blocks --seeds 2` (break rate >= 0.5)
task: stack_three_blocks
failures:
- type: grasp
  keyframes: [1, 7]
- type: slip
  keyframes: [2, 3, 8, 9]
- type: translation_x
  keyframes: [1, 4, 7, 10]
- type: translation_y
  keyframes: [0, 1, 4, 7, 10]
- type: translation_z
  keyframes: [1, 10]
- type: rotation_x
  keyframes: [1, 4, 7, 10]
- type: rotation_y
  keyframes: [1, 4, 10]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [4, 5]
  - [5, 6]
  - [6, 7]
- type: wrong_object
  original: blue_block
  alternatives: [red_block, green_block]
- type: wrong_object
  original: red_block
  alternatives: [blue_block, green_block]
- type: wrong_object
  original: green_block
  alternatives: [blue_block, red_block]
