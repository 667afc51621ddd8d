name: push_buttons_in_order
family: button
description: Press the yellow button first, then the purple button.
randomisation: both buttons x 0.45-0.65 m, y -0.22-0.22 m, yaw +-0.5 rad.
success_condition: both buttons were pressed and the yellow one first.
order_matters: true
min_separation_m: 0.12
fixtures:
  - {name: yellow_button, kind: button, color: yellow, description: yellow button, place: {x: [0.45, 0.65], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
  - {name: purple_button, kind: button, color: purple, description: purple button, place: {x: [0.45, 0.65], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
keyframes:
  - {anchor: yellow_button, point: top, offset: [0, 0, 0.08], gripper: close, subtask: ["move the closed gripper above the yellow button", "go over the yellow button"]}
  - {anchor: yellow_button, point: top, offset: [0, 0, -0.004], subtask: ["press the yellow button", "push the yellow button down"]}
  - {anchor: gripper, offset: [0, 0, 0.08], subtask: ["move up from the yellow button", "lift the gripper off the yellow button"]}
  - {anchor: purple_button, point: top, offset: [0, 0, 0.08], subtask: ["move above the purple button", "go over the purple button"]}
  - {anchor: purple_button, point: top, offset: [0, 0, -0.004], subtask: ["press the purple button", "push the purple button down"]}
  - {anchor: gripper, offset: [0, 0, 0.08], subtask: ["move up from the purple button", "lift the gripper off the purple button"]}
success:
  pressed_in_order: {buttons: [yellow_button, purple_button]}
