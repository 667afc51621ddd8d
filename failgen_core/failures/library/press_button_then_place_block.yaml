# written by `failatlas sweep --task press_button_then_place_block --seeds 1` (break rate >= 0.34)
task: press_button_then_place_block
failures:
- type: grasp
  keyframes: [4]
- type: slip
  keyframes: [5, 6]
- type: translation_x
  keyframes: [1, 4, 7]
- type: translation_y
  keyframes: [1, 4, 7]
- type: translation_z
  keyframes: [1, 4]
- type: rotation_x
  keyframes: [4]
- type: rotation_y
  keyframes: [1, 7]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
