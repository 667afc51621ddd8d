# written by `failatlas sweep --task stack_two_blocks --seeds 2` (break rate >= 0.5)
task: stack_two_blocks
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1, 4]
- type: translation_y
  keyframes: [1, 4]
- type: translation_z
  keyframes: [0, 1]
- type: rotation_x
  keyframes: [1, 2, 4]
- type: rotation_y
  keyframes: [1]
- type: rotation_z
  keyframes: [1]
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: green_bar
  alternatives: [yellow_block, green_cylinder]
- type: wrong_object
  original: yellow_block
  alternatives: [green_bar, green_cylinder]
