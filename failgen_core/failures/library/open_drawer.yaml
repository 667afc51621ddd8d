# written by `failatlas sweep --task open_drawer --seeds 2` (break rate >= 0.5)
task: open_drawer
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1, 2]
- type: translation_y
  keyframes: [1, 2]
- type: translation_z
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: rotation_z
  keyframes: [0, 1, 2]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
