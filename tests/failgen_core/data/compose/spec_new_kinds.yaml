# A compose spec with a generated mesh shape and a revolute fixture: its output is the golden file beside it.
tasks:
  - name: golden_dial_and_mug
    family: golden_new_kinds
    objects:
      - {name: green_mug, shape: mug, size: [0.028, 0.075], color: green, description: green mug,
         place: {x: [0.45, 0.52], y: [0.12, 0.2], yaw: [-0.6, 0.6]}}
      - {name: green_ring, shape: ring, size: [0.04, 0.012], color: green, description: green ring, distractor: true}
    fixtures:
      - {name: dial, kind: knob, color: red, description: red dial, place: {x: [0.45, 0.55], y: [-0.2, -0.12]}}
      - {name: plate, kind: plate, color: white, description: plate, place: {x: [0.6, 0.65], y: [-0.05, 0.05]}}
    steps:
      - turn_knob: {fixture: dial, turn_rad: 1.0}
      - pick_place_on: {object: green_mug, target: plate}
