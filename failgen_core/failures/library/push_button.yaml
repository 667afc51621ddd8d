# written by `failatlas sweep --task push_button --seeds 2` (break rate >= 0.5)
task: push_button
failures:
- type: grasp
  keyframes: [0]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [0]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: red_button
  alternatives: [blue_button]
