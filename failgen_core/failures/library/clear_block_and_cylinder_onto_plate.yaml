# written by `failatlas sweep --task clear_block_and_cylinder_onto_plate --seeds 2` (break rate >= 0.5)
task: clear_block_and_cylinder_onto_plate
failures:
- type: grasp
  keyframes: [1, 7]
- type: slip
  keyframes: [2, 3, 8, 9]
- type: translation_x
  keyframes: [1, 4, 7, 10]
- type: translation_y
  keyframes: [1, 4, 7, 10]
- type: translation_z
  keyframes: [1, 7]
- type: rotation_x
  keyframes: [7, 10]
- type: rotation_y
  keyframes: [1, 4, 7, 10]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [6, 7]
- type: wrong_object
  original: pink_block
  alternatives: [blue_block]
