# written by `failatlas sweep --task lift_red_mug --seeds 2` (break rate >= 0.5)
task: lift_red_mug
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
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: red_mug
  alternatives: [blue_mug, red_cylinder]
