# written by `failatlas sweep --task open_crate_door --seeds 2` (break rate >= 0.5)
task: open_crate_door
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [4]
- type: translation_z
  keyframes: [3]
- type: rotation_y
  keyframes: [1]
- type: rotation_z
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
