# written by `failatlas sweep --task pick_and_lift --seeds 2` (break rate >= 0.5)
task: pick_and_lift
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: [1]
- type: translation_z
  keyframes: [1, 2]
- type: rotation_x
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: rotation_z
  keyframes: [1]
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
- type: wrong_object
  original: red_bar
  alternatives: [blue_bar]
