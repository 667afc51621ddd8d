# written by `failatlas sweep --task put_orange_block_in_tray --seeds 1` (break rate >= 0.34)
task: put_orange_block_in_tray
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1, 4]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: orange_block
  alternatives: [red_block]
