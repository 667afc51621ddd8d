# written by `failatlas sweep --task put_block_in_drawer --seeds 2` (break rate >= 0.5)
task: put_block_in_drawer
failures:
- type: grasp
  keyframes: [1, 5]
- type: slip
  keyframes: [2, 6, 7]
- type: translation_x
  keyframes: [1, 2, 5, 7]
- type: translation_y
  keyframes: [1, 5, 7]
- type: translation_z
  keyframes: [1, 2, 3, 4]
- type: rotation_x
  keyframes: [4, 5, 7]
- type: rotation_y
  keyframes: [1, 2, 5, 8]
- type: rotation_z
  keyframes: [0, 1, 2, 5]
- type: no_rotation
  keyframes: [5]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [4, 5]
  - [5, 6]
  - [6, 7]
- type: wrong_object
  original: red_bar
  alternatives: [red_cylinder]
