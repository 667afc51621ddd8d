# written by `failatlas sweep --task put_bar_in_open_drawer --seeds 2` (break rate >= 0.5)
task: put_bar_in_open_drawer
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: [1]
- type: translation_z
  keyframes: [1]
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [4]
- type: rotation_z
  keyframes: [1]
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: blue_bar
  alternatives: [blue_cylinder]
