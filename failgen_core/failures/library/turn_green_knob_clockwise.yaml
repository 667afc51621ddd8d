# written by `failatlas sweep --task turn_green_knob_clockwise --seeds 2` (break rate >= 0.5)
task: turn_green_knob_clockwise
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_z
  keyframes: [3]
- type: no_rotation
  keyframes: [3]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: green_knob
  alternatives: [white_knob]
