# written by `failatlas sweep --task press_button_then_open_drawer --seeds 1` (break rate >= 0.34)
task: press_button_then_open_drawer
failures:
- type: grasp
  keyframes: [4]
- type: translation_x
  keyframes: [1, 4, 5]
- type: translation_y
  keyframes: [1, 4]
- type: translation_z
  keyframes: [1, 4]
- type: rotation_x
  keyframes: [1]
- type: rotation_z
  keyframes: [4, 5]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
  - [4, 5]
