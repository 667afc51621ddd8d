# written by `failatlas sweep --task put_in_box_and_close --seeds 2` (break rate >= 0.5)
task: put_in_box_and_close
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1, 3, 4, 6]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1, 6, 7]
- type: rotation_x
  keyframes: [1, 3, 5, 6]
- type: rotation_y
  keyframes: [1, 3, 4, 6, 7]
- type: rotation_z
  keyframes: [1, 3, 4, 5, 6]
- type: no_rotation
  keyframes: [1, 3]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
  - [6, 7]
  - [7, 8]
