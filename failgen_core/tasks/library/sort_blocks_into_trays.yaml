name: sort_blocks_into_trays
family: place
description: Put the red block into the red tray and the blue block into the blue tray.
randomisation: trays x 0.6-0.66 m on the left and right (y +-0.14-0.2 m); blocks x 0.4-0.5 m, y -0.12-0.12 m.
success_condition: each block lies inside the tray of its colour, released.
order_matters: true
min_separation_m: 0.08
fixtures:
  - {name: red_tray, kind: tray, color: red, description: red tray, place: {x: [0.6, 0.66], y: [0.14, 0.2], yaw: [-0.2, 0.2]}}
  - {name: blue_tray, kind: tray, color: blue, description: blue tray, place: {x: [0.6, 0.66], y: [-0.2, -0.14], yaw: [-0.2, 0.2]}}
objects:
  - {name: red_block, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red block,
     place: {x: [0.4, 0.5], y: [-0.12, 0.12], yaw: [-0.5, 0.5]}}
  - {name: blue_block, shape: box, size: [0.04, 0.04, 0.04], color: blue, description: blue block,
     place: {x: [0.4, 0.5], y: [-0.12, 0.12], yaw: [-0.5, 0.5]}}
keyframes:
  - {anchor: red_block, offset: [0, 0, 0.1], gripper: open, subtask: ["move above the red block", "hover over the red block"]}
  - {anchor: red_block, gripper: close, subtask: ["grasp the red block", "pick up the red block"]}
  - {anchor: red_block, offset: [0, 0, 0.12], subtask: ["lift the red block", "raise the red block"]}
  - {anchor: red_tray, point: interior, offset: [0, 0, 0.12], subtask: ["carry the red block above the red tray", "move the red block over the red tray"]}
  - {anchor: red_tray, point: interior, offset: [0, 0, 0.035], gripper: open, subtask: ["put the red block in the red tray", "drop the red block into the red tray"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move up from the red tray", "retreat from the red tray"]}
  - {anchor: blue_block, offset: [0, 0, 0.1], subtask: ["move above the blue block", "hover over the blue block"]}
  - {anchor: blue_block, gripper: close, subtask: ["grasp the blue block", "pick up the blue block"]}
  - {anchor: blue_block, offset: [0, 0, 0.12], subtask: ["lift the blue block", "raise the blue block"]}
  - {anchor: blue_tray, point: interior, offset: [0, 0, 0.12], subtask: ["carry the blue block above the blue tray", "move the blue block over the blue tray"]}
  - {anchor: blue_tray, point: interior, offset: [0, 0, 0.035], gripper: open, subtask: ["put the blue block in the blue tray", "drop the blue block into the blue tray"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move up from the blue tray", "retreat from the blue tray"]}
success:
  all:
    - inside: {object: red_block, container: red_tray}
    - inside: {object: blue_block, container: blue_tray}
