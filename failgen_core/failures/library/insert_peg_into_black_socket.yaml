# written by `failatlas sweep --task insert_peg_into_black_socket --seeds 1` (break rate >= 0.34)
task: insert_peg_into_black_socket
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
  keyframes: [1]
- type: rotation_y
  keyframes: [1]
- type: wrong_sequence
  pairs:
  - [0, 1]
