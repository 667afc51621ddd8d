# written by `failatlas sweep --task place_cylinder_then_press_button --seeds 1` (break rate >= 0.34)
task: place_cylinder_then_press_button
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1, 7]
- type: translation_y
  keyframes: [1, 7]
- type: translation_z
  keyframes: [1, 7]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [6, 7]
