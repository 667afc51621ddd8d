# written by `failatlas sweep --task lift_yellow_l_block --seeds 2` (break rate >= 0.5)
task: lift_yellow_l_block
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
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: yellow_l
  alternatives: [cyan_l, yellow_bar]
