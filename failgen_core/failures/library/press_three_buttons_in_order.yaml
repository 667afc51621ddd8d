# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: press_three_buttons_in_order
failures:
- type: translation_x
  keyframes: &id001 [1, 4, 7]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 4, 7]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 4, 7]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
  - [6, 7]
- type: wrong_object
  original: orange_button
  alternatives: [green_button, white_button]
- type: wrong_object
  original: green_button
  alternatives: [white_button, orange_button]
- type: wrong_object
  original: white_button
  alternatives: [green_button, orange_button]
