# written by `failatlas sweep --task put_blue_mug_on_plate --seeds 2` (break rate >= 0.5)
task: put_blue_mug_on_plate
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
  keyframes: [1]
- type: rotation_x
  keyframes: [1, 4]
- type: rotation_y
  keyframes: [1, 4]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: blue_mug
  alternatives: [white_mug]
