# written by `failatlas sweep --task put_cyan_bar_in_green_tray --seeds 1` (break rate >= 0.34)
task: put_cyan_bar_in_green_tray
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
