# written by `failatlas sweep --task clear_two_bars_into_tray --seeds 2` (break rate >= 0.5)
task: clear_two_bars_into_tray
failures:
- type: grasp
  keyframes: [1, 7]
- type: slip
  keyframes: [2, 3, 8, 9]
- type: translation_x
  keyframes: [1, 7]
- type: translation_y
  keyframes: [1, 7]
- type: translation_z
  keyframes: [1, 7]
- type: rotation_x
  keyframes: [1, 7]
- type: rotation_y
  keyframes: [4, 7, 10]
- type: rotation_z
  keyframes: [1, 7]
- type: no_rotation
  keyframes: [1, 7]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [6, 7]
- type: wrong_object
  original: red_bar
  alternatives: [green_bar]
- type: wrong_object
  original: green_bar
  alternatives: [red_bar]
