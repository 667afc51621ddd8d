name: place_in_tray
family: place
description: Put the purple bar into the tray.
randomisation: bar x 0.42-0.62 m, y -0.22-0.22 m, yaw 1.3-1.85 rad; tray x 0.5-0.65 m, y -0.2-0.2 m; a look-alike purple cylinder.
success_condition: the purple bar lies inside the tray, released.
objects:
  - {name: purple_bar, shape: box, size: [0.11, 0.035, 0.035], color: purple, description: purple bar,
     place: {x: [0.42, 0.62], y: [-0.22, 0.22], yaw: [1.3, 1.85]}}
  - {name: purple_cylinder, shape: cylinder, size: [0.02, 0.045], color: purple, description: purple cylinder, distractor: true,
     place: {x: [0.42, 0.62], y: [-0.22, 0.22]}}
fixtures:
  - {name: tray, kind: tray, color: grey, description: tray, place: {x: [0.5, 0.65], y: [-0.2, 0.2], yaw: [-0.3, 0.3]}}
keyframes:
  - {anchor: purple_bar, offset: [0, 0, 0.1], orient: world, gripper: open, subtask: ["move above the purple bar", "hover over the purple bar"]}
  - {anchor: purple_bar, gripper: close, subtask: ["grasp the purple bar", "pick up the purple bar"]}
  - {anchor: purple_bar, offset: [0, 0, 0.12], subtask: ["lift the purple bar", "raise the purple bar"]}
  - {anchor: tray, point: interior, offset: [0, 0, 0.12], subtask: ["carry the bar above the tray", "move the purple bar over the tray"]}
  - {anchor: tray, point: interior, offset: [0, 0, 0.035], gripper: open, subtask: ["lower the bar into the tray and release it", "drop the purple bar in the tray"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat from the tray"]}
success:
  inside: {object: purple_bar, container: tray}
