# written by `failatlas sweep --task turn_purple_dial_far --seeds 2` (break rate >= 0.5)
task: turn_purple_dial_far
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
  keyframes: [1, 3]
- type: rotation_x
  keyframes: [1, 3]
- type: rotation_y
  keyframes: [1]
- type: rotation_z
  keyframes: [3]
- type: no_rotation
  keyframes: [3]
- type: wrong_sequence
  pairs:
  - [0, 1]
