# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: open_drawer_put_cylinder_in
failures:
- type: grasp
  keyframes: [1, 5]
- type: slip
  keyframes: [6, 7]
- type: translation_x
  keyframes: &id001 [1, 2, 5, 8]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 2, 5, 8]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 2, 5, 8]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [1, 2]
  - [4, 5]
  - [7, 8]
- type: wrong_object
  original: yellow_cylinder
  alternatives: [yellow_block]
