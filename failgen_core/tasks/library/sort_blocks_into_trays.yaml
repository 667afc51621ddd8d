name: sort_blocks_into_trays
family: place
description: Put the red bar into the red tray and the blue bar into the blue tray.
randomisation: trays x 0.6-0.66 m on the left and right (y +-0.14-0.2 m); bars x 0.4-0.5 m, y -0.12-0.12 m.
success_condition: each bar lies inside the tray of its colour, released.
order_matters: true
fixtures:
  - {name: red_tray, kind: tray, color: red, description: red tray, place: {x: [0.62, 0.68], y: [0.15, 0.21], yaw: [-0.2, 0.2]}}
  - {name: blue_tray, kind: tray, color: blue, description: blue tray, place: {x: [0.62, 0.68], y: [-0.21, -0.15], yaw: [-0.2, 0.2]}}
objects:
  - {name: red_bar, shape: box, size: [0.11, 0.035, 0.035], color: red, description: red bar,
     place: {x: [0.36, 0.5], y: [-0.12, 0.12], yaw: [1.3, 1.85]}}
  - {name: blue_bar, shape: box, size: [0.11, 0.035, 0.035], color: blue, description: blue bar,
     place: {x: [0.36, 0.5], y: [-0.12, 0.12], yaw: [1.3, 1.85]}}
keyframes:
  - {anchor: red_bar, offset: [0, 0, 0.1], orient: world, gripper: open, subtask: ["move above the red bar", "hover over the red bar"]}
  - {anchor: red_bar, gripper: close, subtask: ["grasp the red bar", "pick up the red bar"]}
  - {anchor: red_bar, offset: [0, 0, 0.12], subtask: ["lift the red bar", "raise the red bar"]}
  - {anchor: red_tray, point: interior, offset: [0, 0, 0.12], subtask: ["carry the red bar above the red tray", "move the red bar over the red tray"]}
  - {anchor: red_tray, point: interior, offset: [0, 0, 0.035], gripper: open, subtask: ["put the red bar in the red tray", "drop the red bar into the red tray"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move up from the red tray", "retreat from the red tray"]}
  - {anchor: blue_bar, offset: [0, 0, 0.1], orient: world, subtask: ["move above the blue bar", "hover over the blue bar"]}
  - {anchor: blue_bar, gripper: close, subtask: ["grasp the blue bar", "pick up the blue bar"]}
  - {anchor: blue_bar, offset: [0, 0, 0.12], subtask: ["lift the blue bar", "raise the blue bar"]}
  - {anchor: blue_tray, point: interior, offset: [0, 0, 0.12], subtask: ["carry the blue bar above the blue tray", "move the blue bar over the blue tray"]}
  - {anchor: blue_tray, point: interior, offset: [0, 0, 0.035], gripper: open, subtask: ["put the blue bar in the blue tray", "drop the blue bar into the blue tray"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move up from the blue tray", "retreat from the blue tray"]}
success:
  all:
    - inside: {object: red_bar, container: red_tray}
    - inside: {object: blue_bar, container: blue_tray}
