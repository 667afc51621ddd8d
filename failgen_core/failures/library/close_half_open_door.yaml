# written by `failatlas sweep --task close_half_open_door --seeds 2` (break rate >= 0.5)
task: close_half_open_door
failures:
- type: translation_x
  keyframes: [3]
