# written by `failatlas sweep --task put_cylinder_in_box_and_close --seeds 2` (break rate >= 0.5)
task: put_cylinder_in_box_and_close
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1]
- type: translation_y
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1, 4]
- type: rotation_y
  keyframes: [1, 4]
- type: rotation_z
  keyframes: [4]
- type: wrong_sequence
  pairs:
  - [0, 1]
