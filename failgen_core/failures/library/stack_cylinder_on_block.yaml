# written by `failatlas sweep --task stack_cylinder_on_block --seeds 1` (break rate >= 0.34)
task: stack_cylinder_on_block
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1, 4]
- type: translation_y
  keyframes: [1, 4]
- type: translation_z
  keyframes: [1, 4]
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [1, 4]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: purple_cylinder
  alternatives: [purple_block]
