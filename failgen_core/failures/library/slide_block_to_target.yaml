# written by `failatlas sweep --task slide_block_to_target --seeds 2` (break rate >= 0.5)
task: slide_block_to_target
failures:
- type: grasp
  keyframes: [0]
- type: slip
  keyframes: [1, 2, 3]
- type: translation_x
  keyframes: [1, 2]
- type: translation_y
  keyframes: [2, 3]
- type: translation_z
  keyframes: [1, 2]
- type: rotation_x
  keyframes: [1, 2]
- type: rotation_z
  keyframes: [1, 2]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [2, 3]
