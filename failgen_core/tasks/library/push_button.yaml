name: push_button
family: button
description: Press the red button with the closed gripper.
randomisation: button x 0.45-0.65 m, y -0.2-0.2 m, yaw +-0.5 rad; a blue look-alike button elsewhere.
success_condition: the red button was pressed down at least 60% of its travel.
fixtures:
  - {name: red_button, kind: button, color: red, description: red button, place: {x: [0.45, 0.65], y: [-0.2, 0.2], yaw: [-0.5, 0.5]}}
  - {name: blue_button, kind: button, color: blue, description: blue button, place: {x: [0.45, 0.65], y: [-0.2, 0.2], yaw: [-0.5, 0.5]}}
keyframes:
  - {anchor: red_button, point: top, offset: [0, 0, 0.08], gripper: close, subtask: ["close the gripper above the red button", "move the closed gripper over the red button"]}
  - {anchor: red_button, point: top, offset: [0, 0, -0.004], subtask: ["press the red button", "push the red button down"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper back up", "release the button by moving up"]}
success:
  all:
    - pressed: {button: red_button}
    - not: {pressed: {button: blue_button}}
