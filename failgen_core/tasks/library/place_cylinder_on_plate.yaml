name: place_cylinder_on_plate
family: place
description: Put the blue cylinder upright on the white plate.
randomisation: cylinder and a look-alike blue block x 0.42-0.62 m, y -0.22-0.22 m; plate x 0.5-0.65 m, y -0.2-0.2 m.
success_condition: the blue cylinder stands upright on the plate, released.
objects:
  - {name: blue_cylinder, shape: cylinder, size: [0.022, 0.06], color: blue, description: blue cylinder,
     place: {x: [0.42, 0.62], y: [-0.22, 0.22]}}
  - {name: blue_block, shape: box, size: [0.04, 0.04, 0.06], color: blue, description: blue block, distractor: true,
     place: {x: [0.42, 0.62], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
fixtures:
  - {name: plate, kind: plate, color: white, description: plate, place: {x: [0.5, 0.65], y: [-0.2, 0.2]}}
keyframes:
  - {anchor: blue_cylinder, offset: [0, 0, 0.1], gripper: open, subtask: ["move above the blue cylinder", "hover over the blue cylinder"]}
  - {anchor: blue_cylinder, offset: [0, 0, 0.005], gripper: close, subtask: ["grasp the blue cylinder", "pick up the blue cylinder"]}
  - {anchor: blue_cylinder, offset: [0, 0, 0.12], subtask: ["lift the blue cylinder", "raise the blue cylinder"]}
  - {anchor: plate, point: top, offset: [0, 0, 0.13], subtask: ["carry the cylinder above the plate", "move the blue cylinder over the plate"]}
  - {anchor: plate, point: top, offset: [0, 0, 0.037], gripper: open, subtask: ["set the cylinder down on the plate and release it", "place the blue cylinder on the plate"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat from the plate"]}
success:
  all:
    - on_top: {object: blue_cylinder, support: plate}
    - upright: {object: blue_cylinder}
