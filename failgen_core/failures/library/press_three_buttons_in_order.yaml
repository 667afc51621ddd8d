# written by `failatlas sweep --task press_three_buttons_in_order --seeds 2` (break rate >= 0.5)
task: press_three_buttons_in_order
failures:
- type: translation_x
  keyframes: [1, 4, 7]
- type: translation_y
  keyframes: [1, 4, 7]
- type: translation_z
  keyframes: [1, 4, 7]
- type: rotation_x
  keyframes: [1, 4]
- type: rotation_y
  keyframes: [1, 4, 7]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: orange_button
  alternatives: [green_button, white_button]
- type: wrong_object
  original: green_button
  alternatives: [white_button, orange_button]
- type: wrong_object
  original: white_button
  alternatives: [green_button, orange_button]
