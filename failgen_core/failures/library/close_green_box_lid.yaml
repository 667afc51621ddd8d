# written by `failatlas sweep --task close_green_box_lid --seeds 2` (break rate >= 0.5)
task: close_green_box_lid
failures: []
