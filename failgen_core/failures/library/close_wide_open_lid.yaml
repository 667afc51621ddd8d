# written by `failatlas sweep --task close_wide_open_lid --seeds 2` (break rate >= 0.5)
task: close_wide_open_lid
failures: []
