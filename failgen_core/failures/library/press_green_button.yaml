# written by `failatlas sweep --task press_green_button --seeds 2` (break rate >= 0.5)
task: press_green_button
failures:
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: green_button
  alternatives: [yellow_button]
