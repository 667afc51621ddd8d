# written by `failatlas sweep --task put_green_block_on_shelf --seeds 2` (break rate >= 0.5)
task: put_green_block_on_shelf
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [1, 4]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: green_block
  alternatives: [cyan_block]
