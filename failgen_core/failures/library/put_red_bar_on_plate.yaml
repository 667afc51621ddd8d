# written by `failatlas sweep --task put_red_bar_on_plate --seeds 1` (break rate >= 0.34)
task: put_red_bar_on_plate
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1, 4]
- type: translation_y
  keyframes: [4]
- type: translation_z
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: rotation_z
  keyframes: [1]
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: red_bar
  alternatives: [red_cylinder]
