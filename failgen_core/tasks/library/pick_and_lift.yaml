name: pick_and_lift
family: pick_and_lift
description: Pick up the red bar and lift it above the table.
randomisation: bar position x 0.45-0.62 m, y -0.18-0.18 m, yaw 1.3-1.85 rad (across the gripper's start orientation); a blue look-alike bar elsewhere.
success_condition: the red bar's centre is at least 10 cm above its start.
objects:
  - name: red_bar
    shape: box
    size: [0.16, 0.035, 0.035]
    color: red
    description: red bar
    place: {x: [0.45, 0.62], y: [-0.18, 0.18], yaw: [1.3, 1.85]}
  - name: blue_bar
    shape: box
    size: [0.16, 0.035, 0.035]
    color: blue
    description: blue bar
    distractor: true
    place: {x: [0.4, 0.65], y: [-0.25, 0.25], yaw: [-1.5, 1.5]}
keyframes:
  - anchor: red_bar
    offset: [0, 0, 0.1]
    orient: world
    gripper: open
    subtask: ["move the gripper above the red bar", "bring the open gripper over the red bar"]
  - anchor: red_bar
    offset: [0, 0, 0.0]
    gripper: close
    subtask: ["lower the gripper onto the red bar and grasp it", "grasp the red bar"]
  - anchor: red_bar
    offset: [0, 0, 0.15]
    subtask: ["lift the red bar", "raise the red bar off the table"]
success:
  lifted: {object: red_bar, height_m: 0.1}
