# written by `failatlas sweep --task turn_red_knob --seeds 2` (break rate >= 0.5)
task: turn_red_knob
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1, 2, 3]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1, 3]
- type: rotation_y
  keyframes: [1]
- type: no_rotation
  keyframes: [3]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: red_knob
  alternatives: [blue_knob]
