name: pick_named_among_lookalikes
family: pick_and_lift
description: Pick up the red bar among look-alike orange and pink bars and lift it.
randomisation: positions of all three bars x 0.42-0.64 m, y -0.22-0.22 m, yaw 1.3-1.85 rad.
success_condition: the red bar is 10 cm above its start and no look-alike has been lifted.
objects:
  - {name: red_bar, shape: box, size: [0.16, 0.035, 0.035], color: red, description: red bar,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [1.3, 1.85]}}
  - {name: orange_bar, shape: box, size: [0.16, 0.035, 0.035], color: orange, description: orange bar, distractor: true,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-1.5, 1.5]}}
  - {name: pink_bar, shape: box, size: [0.16, 0.035, 0.035], color: pink, description: pink bar, distractor: true,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-1.5, 1.5]}}
keyframes:
  - {anchor: red_bar, offset: [0, 0, 0.1], orient: world, gripper: open,
     subtask: ["move the gripper above the red bar", "hover over the red bar, not the orange or pink one"]}
  - {anchor: red_bar, gripper: close, subtask: ["grasp the red bar", "close the gripper on the red bar"]}
  - {anchor: red_bar, offset: [0, 0, 0.15], subtask: ["lift the red bar", "raise the red bar up"]}
success:
  all:
    - lifted: {object: red_bar, height_m: 0.1}
    - not: {lifted: {object: orange_bar, height_m: 0.03}}
    - not: {lifted: {object: pink_bar, height_m: 0.03}}
