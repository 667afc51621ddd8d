# written by `failatlas sweep --task press_button_then_close_lid --seeds 1` (break rate >= 0.34)
task: press_button_then_close_lid
failures:
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1]
- type: rotation_z
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
