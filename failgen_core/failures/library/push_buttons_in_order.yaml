# written by `failatlas sweep --task push_buttons_in_order --seeds 2` (break rate >= 0.5)
task: push_buttons_in_order
failures:
- type: grasp
  keyframes: [0]
- type: translation_x
  keyframes: [1, 4]
- type: translation_y
  keyframes: [1, 4]
- type: translation_z
  keyframes: [0, 1]
- type: rotation_x
  keyframes: [4]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: yellow_button
  alternatives: [purple_button]
- type: wrong_object
  original: purple_button
  alternatives: [yellow_button]
