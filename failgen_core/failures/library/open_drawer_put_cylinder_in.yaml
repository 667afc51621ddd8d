# written by `failatlas sweep --task open_drawer_put_cylinder_in --seeds 2` (break rate >= 0.5)
task: open_drawer_put_cylinder_in
failures:
- type: grasp
  keyframes: [1, 5]
- type: slip
  keyframes: [6, 7]
- type: translation_x
  keyframes: [2, 5]
- type: translation_y
  keyframes: [1, 5]
- type: translation_z
  keyframes: [1, 5]
- type: rotation_x
  keyframes: [1, 8]
- type: rotation_y
  keyframes: [1, 5]
- type: rotation_z
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [4, 5]
  - [7, 8]
- type: wrong_object
  original: yellow_cylinder
  alternatives: [yellow_block]
