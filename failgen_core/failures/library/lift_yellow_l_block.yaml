# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: lift_yellow_l_block
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2]
- type: translation_x
  keyframes: &id001 [1]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
- type: wrong_object
  original: yellow_l
  alternatives: [cyan_l, yellow_bar]
