# A small compose spec: its composed output is the golden file beside it.
tasks:
  - name: golden_stack_and_shelve
    family: golden
    heldout: true
    objects:
      - {name: red_block, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red block,
         place: {x: [0.42, 0.5], y: [-0.2, -0.1], yaw: [-0.4, 0.4]}}
      - {name: blue_block, shape: box, size: [0.05, 0.05, 0.04], color: blue, description: blue block, mass: 0.3,
         place: {x: [0.42, 0.5], y: [0.1, 0.2], yaw: [-0.4, 0.4]}}
      - {name: pink_block, shape: box, size: [0.04, 0.04, 0.04], color: pink, description: pink block, distractor: true}
    fixtures:
      - {name: shelf, kind: shelf, color: wood, description: shelf, place: {x: [0.6, 0.64], y: [-0.05, 0.05]}}
    steps:
      - stack: {objects: [blue_block, red_block]}
      - pick_place_on: {object: blue_block, target: shelf, lift_m: 0.16}
