name: pick_named_among_lookalikes
family: pick_and_lift
description: Pick up the red cube among look-alike orange and pink cubes and lift it.
randomisation: positions of all three cubes x 0.42-0.64 m, y -0.22-0.22 m, yaw +-0.7 rad.
success_condition: the red cube is 10 cm above its start and no look-alike has been lifted.
objects:
  - {name: red_cube, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red cube,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.7, 0.7]}}
  - {name: orange_cube, shape: box, size: [0.04, 0.04, 0.04], color: orange, description: orange cube, distractor: true,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.7, 0.7]}}
  - {name: pink_cube, shape: box, size: [0.04, 0.04, 0.04], color: pink, description: pink cube, distractor: true,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.7, 0.7]}}
keyframes:
  - {anchor: red_cube, offset: [0, 0, 0.1], gripper: open,
     subtask: ["move the gripper above the red cube", "hover over the red cube, not the orange or pink one"]}
  - {anchor: red_cube, gripper: close, subtask: ["grasp the red cube", "close the gripper on the red cube"]}
  - {anchor: red_cube, offset: [0, 0, 0.15], subtask: ["lift the red cube", "raise the red cube up"]}
success:
  all:
    - lifted: {object: red_cube, height_m: 0.1}
    - not: {lifted: {object: orange_cube, height_m: 0.03}}
    - not: {lifted: {object: pink_cube, height_m: 0.03}}
