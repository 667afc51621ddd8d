# written by `failatlas sweep --task turn_blue_dial_back --seeds 2` (break rate >= 0.5)
task: turn_blue_dial_back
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
- type: rotation_y
  keyframes: [3]
- type: rotation_z
  keyframes: [1, 3]
- type: no_rotation
  keyframes: [3]
- type: wrong_sequence
  pairs:
  - [0, 1]
