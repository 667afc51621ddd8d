name: place_in_tray
family: place
description: Put the purple block into the tray.
randomisation: block x 0.42-0.62 m, y -0.22-0.22 m, yaw +-0.6 rad; tray x 0.5-0.65 m, y -0.2-0.2 m; a look-alike purple cylinder.
success_condition: the purple block lies inside the tray, released.
objects:
  - {name: purple_block, shape: box, size: [0.04, 0.04, 0.04], color: purple, description: purple block,
     place: {x: [0.42, 0.62], y: [-0.22, 0.22], yaw: [-0.6, 0.6]}}
  - {name: purple_cylinder, shape: cylinder, size: [0.02, 0.045], color: purple, description: purple cylinder, distractor: true,
     place: {x: [0.42, 0.62], y: [-0.22, 0.22]}}
fixtures:
  - {name: tray, kind: tray, color: grey, description: tray, place: {x: [0.5, 0.65], y: [-0.2, 0.2], yaw: [-0.3, 0.3]}}
keyframes:
  - {anchor: purple_block, offset: [0, 0, 0.1], gripper: open, subtask: ["move above the purple block", "hover over the purple block"]}
  - {anchor: purple_block, gripper: close, subtask: ["grasp the purple block", "pick up the purple block"]}
  - {anchor: purple_block, offset: [0, 0, 0.12], subtask: ["lift the purple block", "raise the purple block"]}
  - {anchor: tray, point: interior, offset: [0, 0, 0.12], subtask: ["carry the block above the tray", "move the purple block over the tray"]}
  - {anchor: tray, point: interior, offset: [0, 0, 0.035], gripper: open, subtask: ["lower the block into the tray and release it", "drop the purple block in the tray"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat from the tray"]}
success:
  inside: {object: purple_block, container: tray}
