# written by `failatlas sweep --task turn_dial_then_open_drawer --seeds 2` (break rate >= 0.5)
task: turn_dial_then_open_drawer
failures:
- type: grasp
  keyframes: [1, 6]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1, 2, 3, 6, 7]
- type: translation_y
  keyframes: [1, 6]
- type: translation_z
  keyframes: [1, 6, 7]
- type: rotation_x
  keyframes: [1, 2, 6]
- type: rotation_y
  keyframes: [6, 7]
- type: rotation_z
  keyframes: [1, 3, 6, 7]
- type: no_rotation
  keyframes: [3]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [5, 6]
  - [6, 7]
