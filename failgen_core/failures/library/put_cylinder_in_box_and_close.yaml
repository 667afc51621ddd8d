# proposed by `failatlas tasks compose` from the recipes' keyframe roles
task: put_cylinder_in_box_and_close
failures:
- type: grasp
  keyframes: [1]
- type: slip
  keyframes: [2, 3]
- type: translation_x
  keyframes: &id001 [1, 4, 8, 9, 10]
- type: translation_y
  keyframes: *id001
- type: translation_z
  keyframes: *id001
- type: rotation_x
  keyframes: &id002 [1, 4, 8, 9, 10]
- type: rotation_y
  keyframes: *id002
- type: rotation_z
  keyframes: *id002
- type: no_rotation
  keyframes: [1, 4, 8, 9, 10]
- type: wrong_sequence
  pairs:
  - [0, 1]
  - [3, 4]
  - [7, 8]
  - [8, 9]
  - [9, 10]
