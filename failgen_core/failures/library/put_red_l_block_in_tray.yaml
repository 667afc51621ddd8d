# written by `failatlas sweep --task put_red_l_block_in_tray --seeds 2` (break rate >= 0.5)
task: put_red_l_block_in_tray
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1, 4]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [1, 4]
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: red_l
  alternatives: [pink_l]
