# written by `failatlas sweep --task close_crate_door --seeds 2` (break rate >= 0.5)
task: close_crate_door
failures:
- type: rotation_y
  keyframes: [3, 4]
