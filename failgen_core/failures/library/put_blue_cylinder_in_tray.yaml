# written by `failatlas sweep --task put_blue_cylinder_in_tray --seeds 1` (break rate >= 0.34)
task: put_blue_cylinder_in_tray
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
  original: blue_cylinder
  alternatives: [cyan_cylinder]
