name: put_block_in_drawer
family: drawer
description: Open the drawer, then put the red bar inside it.
randomisation: cabinet x 0.68-0.72 m, y 0.1-0.16 m, yaw +-0.1 rad; red bar and a look-alike red cylinder on the right.
success_condition: the red bar lies inside the drawer, released.
order_matters: true
objects:
  - {name: red_bar, shape: box, size: [0.11, 0.035, 0.035], color: red, description: red bar,
     place: {x: [0.42, 0.55], y: [-0.25, -0.1], yaw: [1.3, 1.85]}}
  - {name: red_cylinder, shape: cylinder, size: [0.02, 0.045], color: red, description: red cylinder, distractor: true,
     place: {x: [0.42, 0.55], y: [-0.25, -0.05]}}
fixtures:
  - {name: drawer, kind: drawer, color: brown, description: drawer, place: {x: [0.68, 0.72], y: [0.1, 0.16], yaw: [-0.1, 0.1]}}
keyframes:
  - {anchor: drawer, point: handle, offset: [0, 0, 0.1], gripper: open, subtask: ["move above the drawer handle", "go over the handle"]}
  - {anchor: drawer, point: handle, offset: [0, 0, 0.01], gripper: close, subtask: ["grasp the drawer handle", "close the gripper on the handle"]}
  - {anchor: drawer, point: handle, offset: [-0.14, 0, 0.01], gripper: open, subtask: ["pull the drawer open and let go", "open the drawer"]}
  - {anchor: gripper, offset: [0, 0, 0.12], subtask: ["move up from the handle", "retreat from the drawer"]}
  - {anchor: red_bar, offset: [0, 0, 0.1], orient: world, subtask: ["move above the red bar", "hover over the red bar"]}
  - {anchor: red_bar, gripper: close, subtask: ["grasp the red bar", "pick up the red bar"]}
  - {anchor: red_bar, offset: [0, 0, 0.16], subtask: ["lift the red bar", "raise the red bar"]}
  - {anchor: drawer, point: drawer_interior, offset: [-0.01, 0, 0.13], orient: world, subtask: ["carry the bar above the open drawer", "move the red bar over the drawer"]}
  - {anchor: drawer, point: drawer_interior, offset: [-0.01, 0, 0.03], orient: world, gripper: open, reach_tolerance_m: 0.08, reach_why: "the bar touches down in the drawer before the grasp point reaches its target (stopped 5-6.5 cm above, measured); the release drops it in", subtask: ["lower the bar into the drawer and release it", "drop the red bar in the drawer"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat upwards"]}
success:
  inside: {object: red_bar, container: drawer}
