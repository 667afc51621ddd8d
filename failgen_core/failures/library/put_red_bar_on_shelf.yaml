# written by `failatlas sweep --task put_red_bar_on_shelf --seeds 2` (break rate >= 0.5)
task: put_red_bar_on_shelf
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
