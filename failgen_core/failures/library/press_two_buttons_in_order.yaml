# written by `failatlas sweep --task press_two_buttons_in_order --seeds 2` (break rate >= 0.5)
task: press_two_buttons_in_order
failures:
- type: translation_x
  keyframes: [1, 4]
- type: translation_y
  keyframes: [1, 4]
- type: translation_z
  keyframes: [1, 4]
- type: rotation_x
  keyframes: [1, 4]
- type: rotation_y
  keyframes: [1, 4]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: blue_button
  alternatives: [red_button]
- type: wrong_object
  original: red_button
  alternatives: [blue_button]
