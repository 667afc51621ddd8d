# written by `failatlas sweep --task lift_orange_l_among_bars --seeds 2` (break rate >= 0.5)
task: lift_orange_l_among_bars
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1]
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
  original: orange_l
  alternatives: [orange_bar, purple_l]
