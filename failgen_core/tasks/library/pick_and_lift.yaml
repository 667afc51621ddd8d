name: pick_and_lift
family: pick_and_lift
description: Pick up the red block and lift it above the table.
randomisation: block position x 0.45-0.62 m, y -0.18-0.18 m, yaw +-0.6 rad; a blue distractor block elsewhere.
success_condition: the red block's centre is at least 10 cm above its start.
objects:
  - name: red_block
    shape: box
    size: [0.04, 0.04, 0.04]
    color: red
    description: red block
    place: {x: [0.45, 0.62], y: [-0.18, 0.18], yaw: [-0.6, 0.6]}
  - name: blue_block
    shape: box
    size: [0.04, 0.04, 0.04]
    color: blue
    description: blue block
    distractor: true
    place: {x: [0.4, 0.65], y: [-0.25, 0.25], yaw: [-0.6, 0.6]}
keyframes:
  - anchor: red_block
    offset: [0, 0, 0.1]
    gripper: open
    subtask: ["move the gripper above the red block", "bring the open gripper over the red block"]
  - anchor: red_block
    offset: [0, 0, 0.0]
    gripper: close
    subtask: ["lower the gripper onto the red block and grasp it", "grasp the red block"]
  - anchor: red_block
    offset: [0, 0, 0.15]
    subtask: ["lift the red block", "raise the red block off the table"]
success:
  lifted: {object: red_block, height_m: 0.1}
