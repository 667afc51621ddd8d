name: stack_two_blocks
family: stack
description: Stack the green bar on top of the yellow block.
randomisation: both blocks and a look-alike green cylinder placed x 0.42-0.64 m, y -0.22-0.22 m, yaw +-0.6 rad.
success_condition: the green bar rests on the yellow block's top face, released.
order_matters: true
objects:
  - {name: green_bar, shape: box, size: [0.14, 0.035, 0.035], color: green, description: green bar,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [1.3, 1.85]}}
  - {name: yellow_block, shape: box, size: [0.05, 0.05, 0.04], color: yellow, description: yellow block, mass: 0.3,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.6, 0.6]}}
  - {name: green_cylinder, shape: cylinder, size: [0.02, 0.04], color: green, description: green cylinder, distractor: true,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22]}}
keyframes:
  - {anchor: green_bar, offset: [0, 0, 0.1], orient: world, gripper: open, subtask: ["move above the green bar", "hover over the green bar"]}
  - {anchor: green_bar, gripper: close, subtask: ["grasp the green bar", "pick up the green bar"]}
  - {anchor: green_bar, offset: [0, 0, 0.12], subtask: ["lift the green bar", "raise the green bar"]}
  - {anchor: yellow_block, point: top, offset: [0, 0, 0.1], subtask: ["carry the green bar above the yellow block", "move the green bar over the yellow block"]}
  - {anchor: yellow_block, point: top, offset: [0, 0, 0.023], gripper: open, subtask: ["place the green bar on the yellow block and release it", "set the green bar down on the yellow block"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat upwards"]}
success:
  on_top: {object: green_bar, support: yellow_block}
