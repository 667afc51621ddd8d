# written by `failatlas sweep --task put_block_in_box_and_close --seeds 2` (break rate >= 0.5)
task: put_block_in_box_and_close
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1, 4]
- type: rotation_y
  keyframes: [1, 4]
- type: rotation_z
  keyframes: [4]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
  - [7, 8]
- type: wrong_object
  original: blue_block
  alternatives: [cyan_block]
