# written by `failatlas sweep --task lift_orange_cylinder --seeds 1` (break rate >= 0.34)
task: lift_orange_cylinder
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
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: orange_cylinder
  alternatives: [orange_block]
