name: stack_two_blocks
family: stack
description: Stack the green block on top of the yellow block.
randomisation: both blocks and a look-alike green cylinder placed x 0.42-0.64 m, y -0.22-0.22 m, yaw +-0.6 rad.
success_condition: the green block rests on the yellow block's top face, released.
order_matters: true
objects:
  - {name: green_block, shape: box, size: [0.04, 0.04, 0.04], color: green, description: green block,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.6, 0.6]}}
  - {name: yellow_block, shape: box, size: [0.05, 0.05, 0.04], color: yellow, description: yellow block, mass: 0.3,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.6, 0.6]}}
  - {name: green_cylinder, shape: cylinder, size: [0.02, 0.04], color: green, description: green cylinder, distractor: true,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22]}}
keyframes:
  - {anchor: green_block, offset: [0, 0, 0.1], gripper: open, subtask: ["move above the green block", "hover over the green block"]}
  - {anchor: green_block, gripper: close, subtask: ["grasp the green block", "pick up the green block"]}
  - {anchor: green_block, offset: [0, 0, 0.12], subtask: ["lift the green block", "raise the green block"]}
  - {anchor: yellow_block, point: top, offset: [0, 0, 0.1], subtask: ["carry the green block above the yellow block", "move the green block over the yellow block"]}
  - {anchor: yellow_block, point: top, offset: [0, 0, 0.023], gripper: open, subtask: ["place the green block on the yellow block and release it", "set the green block down on the yellow block"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat upwards"]}
success:
  on_top: {object: green_block, support: yellow_block}
