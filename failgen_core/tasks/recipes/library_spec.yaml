# The composed part of the task library: `failatlas tasks compose failgen_core/tasks/recipes/library_spec.yaml
#   --out failgen_core/tasks/library --failures-out failgen_core/failures/library` rewrites these task files.
# Held-out families (heldout: true): beside, shelf, peg_insert, press_and_open (never in training).
tasks:
  # ---------------------------------------------------------------- pick_lift: approach-grasp-lift
  - name: lift_yellow_bar
    family: pick_lift
    objects:
      - {name: yellow_bar, shape: box, size: [0.12, 0.035, 0.035], color: yellow, description: yellow bar}
      - {name: orange_bar, shape: box, size: [0.12, 0.035, 0.035], color: orange, description: orange bar, distractor: true}
    steps: [{pick: {object: yellow_bar, lift_m: 0.14}}]
  - name: lift_orange_cylinder
    family: pick_lift
    objects:
      - {name: orange_cylinder, shape: cylinder, size: [0.022, 0.06], color: orange, description: orange cylinder}
      - {name: orange_block, shape: box, size: [0.04, 0.04, 0.06], color: orange, description: orange block, distractor: true}
    steps: [{pick: {object: orange_cylinder}}]
  - name: lift_pink_block
    family: pick_lift
    objects:
      - {name: pink_block, shape: box, size: [0.045, 0.045, 0.045], color: pink, description: pink block}
      - {name: purple_block, shape: box, size: [0.045, 0.045, 0.045], color: purple, description: purple block, distractor: true}
    steps: [{pick: {object: pink_block, lift_m: 0.15}}]
  - name: lift_green_bar_among_bars
    family: pick_lift
    objects:
      - {name: green_bar, shape: box, size: [0.11, 0.035, 0.035], color: green, description: green bar}
      - {name: cyan_bar, shape: box, size: [0.11, 0.035, 0.035], color: cyan, description: cyan bar, distractor: true}
      - {name: green_cylinder, shape: cylinder, size: [0.02, 0.045], color: green, description: green cylinder, distractor: true}
    steps: [{pick: {object: green_bar}}]
  # ---------------------------------------------------------------- place_on: carry-and-place on a plate
  - name: put_red_bar_on_plate
    family: place_on
    objects:
      - {name: red_bar, shape: box, size: [0.11, 0.035, 0.035], color: red, description: red bar}
      - {name: red_cylinder, shape: cylinder, size: [0.02, 0.045], color: red, description: red cylinder, distractor: true}
    fixtures: [{name: plate, kind: plate, color: white, description: plate}]
    steps: [{pick_place_on: {object: red_bar, target: plate}}]
  - name: put_green_block_on_plate
    family: place_on
    objects:
      - {name: green_block, shape: box, size: [0.045, 0.045, 0.045], color: green, description: green block}
      - {name: yellow_block, shape: box, size: [0.045, 0.045, 0.045], color: yellow, description: yellow block, distractor: true}
    fixtures: [{name: plate, kind: plate, color: white, description: plate}]
    steps: [{pick_place_on: {object: green_block, target: plate}}]
  - name: put_yellow_cylinder_on_black_plate
    family: place_on
    objects:
      - {name: yellow_cylinder, shape: cylinder, size: [0.022, 0.06], color: yellow, description: yellow cylinder}
      - {name: orange_cylinder, shape: cylinder, size: [0.022, 0.06], color: orange, description: orange cylinder, distractor: true}
    fixtures: [{name: plate, kind: plate, color: black, description: black plate}]
    steps: [{pick_place_on: {object: yellow_cylinder, target: plate}}]
  # ---------------------------------------------------------------- place_in: carry-and-place in a tray
  - name: put_blue_cylinder_in_tray
    family: place_in
    objects:
      - {name: blue_cylinder, shape: cylinder, size: [0.02, 0.05], color: blue, description: blue cylinder}
      - {name: cyan_cylinder, shape: cylinder, size: [0.02, 0.05], color: cyan, description: cyan cylinder, distractor: true}
    fixtures: [{name: tray, kind: tray, color: grey, description: tray}]
    steps: [{pick_place_in: {object: blue_cylinder, target: tray}}]
  - name: put_orange_block_in_tray
    family: place_in
    objects:
      - {name: orange_block, shape: box, size: [0.045, 0.045, 0.04], color: orange, description: orange block}
      - {name: red_block, shape: box, size: [0.045, 0.045, 0.04], color: red, description: red block, distractor: true}
    fixtures: [{name: tray, kind: tray, color: white, description: white tray}]
    steps: [{pick_place_in: {object: orange_block, target: tray}}]
  - name: put_cyan_bar_in_green_tray
    family: place_in
    objects:
      - {name: cyan_bar, shape: box, size: [0.11, 0.035, 0.035], color: cyan, description: cyan bar}
    fixtures:
      - {name: green_tray, kind: tray, color: green, description: green tray}
      - {name: blue_tray, kind: tray, color: blue, description: blue tray}
    steps: [{pick_place_in: {object: cyan_bar, target: green_tray}}]
  # ---------------------------------------------------------------- stack N
  - name: stack_red_on_green
    family: stack
    objects:
      - {name: green_block, shape: box, size: [0.05, 0.05, 0.04], color: green, description: green block, mass: 0.3}
      - {name: red_block, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red block}
      - {name: pink_block, shape: box, size: [0.04, 0.04, 0.04], color: pink, description: pink block, distractor: true}
    steps: [{stack: {objects: [green_block, red_block]}}]
  - name: stack_cylinder_on_block
    family: stack
    objects:
      - {name: white_block, shape: box, size: [0.05, 0.05, 0.04], color: white, description: white block, mass: 0.3}
      - {name: purple_cylinder, shape: cylinder, size: [0.02, 0.05], color: purple, description: purple cylinder}
      - {name: purple_block, shape: box, size: [0.04, 0.04, 0.04], color: purple, description: purple block, distractor: true}
    steps: [{stack: {objects: [white_block, purple_cylinder]}}]
  - name: stack_three_colour_tower
    family: stack
    objects:
      - {name: brown_block, shape: box, size: [0.05, 0.05, 0.04], color: brown, description: brown block, mass: 0.3,
         place: {x: [0.45, 0.6], y: [-0.2, 0.2], yaw: [-0.5, 0.5]}}
      - {name: yellow_block, shape: box, size: [0.04, 0.04, 0.04], color: yellow, description: yellow block}
      - {name: cyan_block, shape: box, size: [0.04, 0.04, 0.04], color: cyan, description: cyan block}
    steps: [{stack: {objects: [brown_block, yellow_block, cyan_block]}}]
  # ---------------------------------------------------------------- beside (held out)
  - name: put_red_block_left_of_blue_block
    family: beside
    heldout: true
    objects:
      - {name: red_block, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red block}
      - {name: blue_block, shape: box, size: [0.05, 0.05, 0.04], color: blue, description: blue block, mass: 0.3}
    steps: [{pick_place_beside: {object: red_block, target: blue_block, side: left}}]
  - name: put_cylinder_right_of_bar
    family: beside
    heldout: true
    objects:
      - {name: green_cylinder, shape: cylinder, size: [0.02, 0.05], color: green, description: green cylinder}
      - {name: white_bar, shape: box, size: [0.11, 0.035, 0.035], color: white, description: white bar, mass: 0.3}
      - {name: green_block, shape: box, size: [0.04, 0.04, 0.05], color: green, description: green block, distractor: true}
    steps: [{pick_place_beside: {object: green_cylinder, target: white_bar, side: right, gap_m: 0.1}}]
  - name: put_yellow_bar_beside_red_cylinder
    family: beside
    heldout: true
    objects:
      - {name: yellow_bar, shape: box, size: [0.11, 0.035, 0.035], color: yellow, description: yellow bar}
      - {name: red_cylinder, shape: cylinder, size: [0.022, 0.05], color: red, description: red cylinder, mass: 0.3}
    steps: [{pick_place_beside: {object: yellow_bar, target: red_cylinder, side: left, gap_m: 0.11}}]
  # ---------------------------------------------------------------- push / slide
  - name: push_red_block_to_target
    family: push
    objects:
      - {name: red_block, shape: box, size: [0.045, 0.045, 0.04], color: red, description: red block,
         place: {x: [0.45, 0.6], y: [-0.2, 0.05], yaw: [-0.3, 0.3]}}
    fixtures: [{name: target, kind: marker, color: yellow, description: yellow target square}]
    steps: [{push: {object: red_block, target: target}}]
  - name: push_yellow_block_to_target
    family: push
    objects:
      - {name: yellow_block, shape: box, size: [0.05, 0.05, 0.04], color: yellow, description: yellow block,
         place: {x: [0.45, 0.6], y: [-0.2, 0.05], yaw: [-0.3, 0.3]}}
      - {name: orange_block, shape: box, size: [0.05, 0.05, 0.04], color: orange, description: orange block, distractor: true,
         place: {x: [0.42, 0.62], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
    fixtures: [{name: target, kind: marker, color: blue, description: blue target square}]
    steps: [{push: {object: yellow_block, target: target}}]
  - name: slide_purple_block_far
    family: push
    objects:
      - {name: purple_block, shape: box, size: [0.045, 0.045, 0.04], color: purple, description: purple block,
         place: {x: [0.45, 0.58], y: [-0.22, 0.0], yaw: [-0.3, 0.3]}}
    fixtures: [{name: target, kind: marker, color: white, description: white target square}]
    steps: [{push: {object: purple_block, target: target, distance_m: [0.17, 0.2]}}]
  # ---------------------------------------------------------------- button
  - name: press_green_button
    family: button
    fixtures:
      - {name: green_button, kind: button, color: green, description: green button}
      - {name: yellow_button, kind: button, color: yellow, description: yellow button}
    steps: [{press: {button: green_button}}]
    success:
      all:
        - pressed: {button: green_button}
        - not: {pressed: {button: yellow_button}}
  - name: press_two_buttons_in_order
    family: button_sequence
    fixtures:
      - {name: red_button, kind: button, color: red, description: red button}
      - {name: blue_button, kind: button, color: blue, description: blue button}
    steps: [{press: {button: blue_button}}, {press: {button: red_button}}]
  - name: press_three_buttons_in_order
    family: button_sequence
    fixtures:
      - {name: green_button, kind: button, color: green, description: green button,
         place: {x: [0.45, 0.52], y: [-0.22, -0.12], yaw: [-0.5, 0.5]}}
      - {name: white_button, kind: button, color: white, description: white button,
         place: {x: [0.55, 0.62], y: [-0.06, 0.06], yaw: [-0.5, 0.5]}}
      - {name: orange_button, kind: button, color: orange, description: orange button,
         place: {x: [0.45, 0.52], y: [0.12, 0.22], yaw: [-0.5, 0.5]}}
    steps: [{press: {button: orange_button}}, {press: {button: green_button}}, {press: {button: white_button}}]
  # ---------------------------------------------------------------- drawer
  - name: open_white_drawer
    family: drawer_open
    fixtures: [{name: drawer, kind: drawer, color: white, description: white drawer}]
    steps: [{open_drawer: {fixture: drawer}}]
  - name: open_grey_drawer
    family: drawer_open
    fixtures: [{name: drawer, kind: drawer, color: grey, description: grey drawer,
                place: {x: [0.68, 0.72], y: [-0.15, 0.15], yaw: [-0.2, 0.2]}}]
    steps: [{open_drawer: {fixture: drawer}}]
  - name: close_white_drawer
    family: drawer_close
    fixtures: [{name: drawer, kind: drawer, color: white, description: white drawer}]
    steps: [{close_drawer: {fixture: drawer}}]
  - name: close_half_open_drawer
    family: drawer_close
    fixtures: [{name: drawer, kind: drawer, color: black, description: black drawer, joint: 0.08}]
    steps: [{close_drawer: {fixture: drawer}}]
  # ---------------------------------------------------------------- lid
  - name: open_purple_box_lid
    family: lid_open
    fixtures: [{name: box, kind: lidbox, color: purple, description: purple box,
                place: {x: [0.45, 0.52], y: [-0.12, 0.12], yaw: [-0.2, 0.2]}}]
    steps: [{open_lid: {fixture: box}}]
  - name: close_green_box_lid
    family: lid_close
    fixtures: [{name: box, kind: lidbox, color: green, description: green box,
                place: {x: [0.5, 0.6], y: [-0.15, 0.15], yaw: [-0.2, 0.2]}}]
    steps: [{close_lid: {fixture: box}}]
  - name: close_wide_open_lid
    family: lid_close
    fixtures: [{name: box, kind: lidbox, color: blue, description: blue box,
                place: {x: [0.5, 0.6], y: [-0.15, 0.15], yaw: [-0.2, 0.2]}}]
    steps: [{close_lid: {fixture: box, angle: 1.35}}]
  # ---------------------------------------------------------------- drawer_store: drawer + place in
  - name: open_drawer_put_cylinder_in
    family: drawer_store
    objects:
      - {name: yellow_cylinder, shape: cylinder, size: [0.02, 0.045], color: yellow, description: yellow cylinder,
         place: {x: [0.42, 0.55], y: [-0.25, -0.1]}}
      - {name: yellow_block, shape: box, size: [0.04, 0.04, 0.045], color: yellow, description: yellow block, distractor: true,
         place: {x: [0.42, 0.55], y: [-0.25, -0.05], yaw: [-0.5, 0.5]}}
    fixtures: [{name: drawer, kind: drawer, color: brown, description: drawer,
                place: {x: [0.68, 0.72], y: [0.1, 0.16], yaw: [-0.1, 0.1]}}]
    steps: [{open_drawer: {fixture: drawer}}, {pick_place_in: {object: yellow_cylinder, target: drawer, lift_m: 0.16}}]
  - name: put_bar_in_open_drawer
    family: drawer_store
    objects:
      - {name: blue_bar, shape: box, size: [0.11, 0.035, 0.035], color: blue, description: blue bar,
         place: {x: [0.42, 0.55], y: [-0.25, -0.1], yaw: [1.3, 1.85]}}
      - {name: blue_cylinder, shape: cylinder, size: [0.02, 0.045], color: blue, description: blue cylinder, distractor: true,
         place: {x: [0.42, 0.55], y: [-0.25, -0.05]}}
    fixtures: [{name: drawer, kind: drawer, color: white, description: white drawer, joint: 0.14,
                place: {x: [0.68, 0.72], y: [0.1, 0.16], yaw: [-0.1, 0.1]}}]
    steps: [{pick_place_in: {object: blue_bar, target: drawer, lift_m: 0.16}}]
  # ---------------------------------------------------------------- box_store: place in a box + close the lid
  - name: put_cylinder_in_box_and_close
    family: box_store
    objects:
      - {name: red_cylinder, shape: cylinder, size: [0.02, 0.045], color: red, description: red cylinder,
         place: {x: [0.42, 0.55], y: [-0.25, -0.1]}}
    fixtures: [{name: box, kind: lidbox, color: white, description: white box, joint: 1.3,
                place: {x: [0.55, 0.62], y: [0.05, 0.15], yaw: [-0.15, 0.15]}}]
    steps: [{pick_place_in: {object: red_cylinder, target: box, lift_m: 0.16}}, {close_lid: {fixture: box, angle: 1.3}}]
  - name: put_block_in_box_and_close
    family: box_store
    objects:
      - {name: blue_block, shape: box, size: [0.04, 0.04, 0.04], color: blue, description: blue block,
         place: {x: [0.42, 0.55], y: [-0.25, -0.1], yaw: [-0.4, 0.4]}}
      - {name: cyan_block, shape: box, size: [0.04, 0.04, 0.04], color: cyan, description: cyan block, distractor: true,
         place: {x: [0.4, 0.5], y: [-0.25, 0.25], yaw: [-0.4, 0.4]}}
    fixtures: [{name: box, kind: lidbox, color: orange, description: box, joint: 1.3,
                place: {x: [0.55, 0.62], y: [0.05, 0.15], yaw: [-0.15, 0.15]}}]
    steps: [{pick_place_in: {object: blue_block, target: box, lift_m: 0.16}}, {close_lid: {fixture: box, angle: 1.3}}]
  - name: put_bar_in_open_box
    family: box_store
    objects:
      - {name: yellow_bar, shape: box, size: [0.11, 0.035, 0.035], color: yellow, description: yellow bar,
         place: {x: [0.42, 0.55], y: [-0.25, -0.1], yaw: [1.25, 1.55]}}
    fixtures: [{name: box, kind: lidbox, color: grey, description: grey box, joint: 1.3,
                place: {x: [0.55, 0.62], y: [0.05, 0.15], yaw: [-0.15, 0.15]}}]
    steps: [{pick_place_in: {object: yellow_bar, target: box, lift_m: 0.16}}]
  # ---------------------------------------------------------------- sort / clear into trays
  - name: sort_cylinders_into_trays
    family: sort
    fixtures:
      - {name: green_tray, kind: tray, color: green, description: green tray, place: {x: [0.62, 0.68], y: [0.15, 0.21], yaw: [-0.2, 0.2]}}
      - {name: yellow_tray, kind: tray, color: yellow, description: yellow tray, place: {x: [0.62, 0.68], y: [-0.21, -0.15], yaw: [-0.2, 0.2]}}
    objects:
      - {name: green_cylinder, shape: cylinder, size: [0.02, 0.05], color: green, description: green cylinder,
         place: {x: [0.36, 0.5], y: [-0.12, 0.12]}}
      - {name: yellow_cylinder, shape: cylinder, size: [0.02, 0.05], color: yellow, description: yellow cylinder,
         place: {x: [0.36, 0.5], y: [-0.12, 0.12]}}
    steps:
      - pick_place_in: {object: green_cylinder, target: green_tray}
      - pick_place_in: {object: yellow_cylinder, target: yellow_tray}
  - name: sort_blocks_by_colour
    family: sort
    fixtures:
      - {name: purple_tray, kind: tray, color: purple, description: purple tray, place: {x: [0.62, 0.68], y: [0.15, 0.21], yaw: [-0.2, 0.2]}}
      - {name: orange_tray, kind: tray, color: orange, description: orange tray, place: {x: [0.62, 0.68], y: [-0.21, -0.15], yaw: [-0.2, 0.2]}}
    objects:
      - {name: orange_block, shape: box, size: [0.045, 0.045, 0.04], color: orange, description: orange block,
         place: {x: [0.36, 0.5], y: [-0.12, 0.12], yaw: [-0.4, 0.4]}}
      - {name: purple_block, shape: box, size: [0.045, 0.045, 0.04], color: purple, description: purple block,
         place: {x: [0.36, 0.5], y: [-0.12, 0.12], yaw: [-0.4, 0.4]}}
    steps:
      - pick_place_in: {object: orange_block, target: orange_tray}
      - pick_place_in: {object: purple_block, target: purple_tray}
  - name: clear_two_bars_into_tray
    family: clear
    fixtures:
      - {name: tray, kind: tray, color: grey, description: tray, place: {x: [0.62, 0.68], y: [-0.05, 0.05], yaw: [-0.2, 0.2]}}
    objects:
      - {name: red_bar, shape: box, size: [0.11, 0.035, 0.035], color: red, description: red bar,
         place: {x: [0.36, 0.5], y: [-0.22, -0.08], yaw: [1.3, 1.85]}}
      - {name: green_bar, shape: box, size: [0.11, 0.035, 0.035], color: green, description: green bar,
         place: {x: [0.36, 0.5], y: [0.08, 0.22], yaw: [1.3, 1.85]}}
    steps:
      - pick_place_in: {object: red_bar, target: tray}
      - pick_place_in: {object: green_bar, target: tray}
  - name: clear_block_and_cylinder_onto_plate
    family: clear
    fixtures:
      - {name: plate, kind: plate, color: white, description: plate, place: {x: [0.6, 0.66], y: [-0.05, 0.05]}}
    objects:
      - {name: blue_block, shape: box, size: [0.04, 0.04, 0.04], color: blue, description: blue block,
         place: {x: [0.38, 0.5], y: [-0.22, -0.1], yaw: [-0.4, 0.4]}}
      - {name: pink_block, shape: box, size: [0.04, 0.04, 0.04], color: pink, description: pink block,
         place: {x: [0.38, 0.5], y: [0.1, 0.22], yaw: [-0.4, 0.4]}}
    steps:
      - pick_place_on: {object: blue_block, target: plate}
      - stack: {objects: [blue_block, pink_block]}
  # ---------------------------------------------------------------- shelf (held out; new fixture)
  - name: put_red_bar_on_shelf
    family: shelf
    heldout: true
    objects:
      - {name: red_bar, shape: box, size: [0.11, 0.035, 0.035], color: red, description: red bar,
         place: {x: [0.4, 0.5], y: [-0.22, 0.22], yaw: [1.3, 1.85]}}
    fixtures: [{name: shelf, kind: shelf, color: wood, description: shelf}]
    steps: [{pick_place_on: {object: red_bar, target: shelf, lift_m: 0.16}}]
  - name: put_blue_cylinder_on_shelf
    family: shelf
    heldout: true
    objects:
      - {name: blue_cylinder, shape: cylinder, size: [0.022, 0.06], color: blue, description: blue cylinder,
         place: {x: [0.4, 0.5], y: [-0.22, 0.22]}}
      - {name: blue_block, shape: box, size: [0.04, 0.04, 0.06], color: blue, description: blue block, distractor: true,
         place: {x: [0.4, 0.5], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
    fixtures: [{name: shelf, kind: shelf, color: white, description: white shelf}]
    steps: [{pick_place_on: {object: blue_cylinder, target: shelf, lift_m: 0.16}}]
  - name: put_green_block_on_shelf
    family: shelf
    heldout: true
    objects:
      - {name: green_block, shape: box, size: [0.045, 0.045, 0.045], color: green, description: green block,
         place: {x: [0.4, 0.5], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
      - {name: cyan_block, shape: box, size: [0.045, 0.045, 0.045], color: cyan, description: cyan block, distractor: true,
         place: {x: [0.4, 0.5], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
    fixtures: [{name: shelf, kind: shelf, color: grey, description: grey shelf}]
    steps: [{pick_place_on: {object: green_block, target: shelf, lift_m: 0.16}}]
  # ---------------------------------------------------------------- peg_insert (held out; new fixture)
  - name: insert_blue_peg
    family: peg_insert
    heldout: true
    objects:
      - {name: blue_peg, shape: cylinder, size: [0.016, 0.1], color: blue, description: blue peg}
    fixtures: [{name: socket, kind: socket, color: grey, description: grey socket}]
    steps: [{insert_peg: {peg: blue_peg, socket: socket}}]
  - name: insert_red_peg_not_orange
    family: peg_insert
    heldout: true
    objects:
      - {name: red_peg, shape: cylinder, size: [0.016, 0.1], color: red, description: red peg}
      - {name: orange_peg, shape: cylinder, size: [0.016, 0.1], color: orange, description: orange peg, distractor: true}
    fixtures: [{name: socket, kind: socket, color: white, description: white socket}]
    steps: [{insert_peg: {peg: red_peg, socket: socket}}]
  - name: insert_peg_into_black_socket
    family: peg_insert
    heldout: true
    objects:
      - {name: yellow_peg, shape: cylinder, size: [0.016, 0.1], color: yellow, description: yellow peg}
    fixtures:
      - {name: black_socket, kind: socket, color: black, description: black socket}
      - {name: white_socket, kind: socket, color: white, description: white socket}
    steps: [{insert_peg: {peg: yellow_peg, socket: black_socket}}]
  # ---------------------------------------------------------------- button + place
  - name: press_button_then_place_block
    family: button_place
    objects:
      - {name: red_block, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red block,
         place: {x: [0.42, 0.55], y: [0.05, 0.22], yaw: [-0.4, 0.4]}}
    fixtures:
      - {name: green_button, kind: button, color: green, description: green button,
         place: {x: [0.45, 0.6], y: [-0.22, -0.1], yaw: [-0.5, 0.5]}}
      - {name: plate, kind: plate, color: white, description: plate, place: {x: [0.58, 0.66], y: [-0.05, 0.12]}}
    steps: [{press: {button: green_button}}, {pick_place_on: {object: red_block, target: plate}}]
  - name: place_cylinder_then_press_button
    family: button_place
    objects:
      - {name: blue_cylinder, shape: cylinder, size: [0.022, 0.06], color: blue, description: blue cylinder,
         place: {x: [0.42, 0.55], y: [0.05, 0.22]}}
    fixtures:
      - {name: red_button, kind: button, color: red, description: red button,
         place: {x: [0.45, 0.6], y: [-0.22, -0.1], yaw: [-0.5, 0.5]}}
      - {name: tray, kind: tray, color: grey, description: tray, place: {x: [0.58, 0.66], y: [-0.02, 0.12], yaw: [-0.2, 0.2]}}
    steps: [{pick_place_in: {object: blue_cylinder, target: tray}}, {press: {button: red_button}}]
  # ---------------------------------------------------------------- press and open (held out)
  - name: press_button_then_open_drawer
    family: press_and_open
    heldout: true
    fixtures:
      - {name: drawer, kind: drawer, color: brown, description: drawer, place: {x: [0.68, 0.72], y: [0.1, 0.16], yaw: [-0.1, 0.1]}}
      - {name: yellow_button, kind: button, color: yellow, description: yellow button,
         place: {x: [0.45, 0.55], y: [-0.25, -0.12], yaw: [-0.5, 0.5]}}
    steps: [{press: {button: yellow_button}}, {open_drawer: {fixture: drawer}}]
  # ---------------------------------------------------------------- mug, ring, L: meshes generated at run time
  - name: lift_red_mug
    family: mug
    objects:
      - {name: red_mug, shape: mug, size: [0.03, 0.08], color: red, description: red mug}
      - {name: blue_mug, shape: mug, size: [0.03, 0.08], color: blue, description: blue mug, distractor: true}
      - {name: red_cylinder, shape: cylinder, size: [0.03, 0.08], color: red, description: red cylinder, distractor: true}
    steps: [{pick: {object: red_mug, lift_m: 0.14}}]
  - name: put_blue_mug_on_plate
    family: mug
    objects:
      - {name: blue_mug, shape: mug, size: [0.028, 0.075], color: blue, description: blue mug}
      - {name: white_mug, shape: mug, size: [0.028, 0.075], color: white, description: white mug, distractor: true}
    fixtures: [{name: plate, kind: plate, color: yellow, description: yellow plate}]
    steps: [{pick_place_on: {object: blue_mug, target: plate}}]
  - name: lift_green_ring
    family: ring
    objects:
      - {name: green_ring, shape: ring, size: [0.04, 0.012], color: green, description: green ring}
      - {name: yellow_ring, shape: ring, size: [0.04, 0.012], color: yellow, description: yellow ring, distractor: true}
    steps: [{pick: {object: green_ring}}]
  - name: put_orange_ring_in_tray
    family: ring
    objects:
      - {name: orange_ring, shape: ring, size: [0.04, 0.012], color: orange, description: orange ring}
      - {name: orange_cylinder, shape: cylinder, size: [0.025, 0.03], color: orange, description: orange cylinder,
         distractor: true}
      - {name: purple_ring, shape: ring, size: [0.04, 0.012], color: purple, description: purple ring, distractor: true}
    fixtures: [{name: tray, kind: tray, color: grey, description: tray}]
    steps: [{pick_place_in: {object: orange_ring, target: tray}}]
  - name: lift_yellow_l_block
    family: lshape
    objects:
      - {name: yellow_l, shape: lshape, size: [0.12, 0.07, 0.03, 0.03], color: yellow, description: yellow L-shaped block}
      - {name: cyan_l, shape: lshape, size: [0.12, 0.07, 0.03, 0.03], color: cyan, description: cyan L-shaped block,
         distractor: true}
      - {name: yellow_bar, shape: box, size: [0.12, 0.03, 0.03], color: yellow, description: yellow bar, distractor: true}
    steps: [{pick: {object: yellow_l}}]
  - name: put_red_l_block_in_tray
    family: lshape
    objects:
      - {name: red_l, shape: lshape, size: [0.11, 0.065, 0.03, 0.03], color: red, description: red L-shaped block}
      - {name: pink_l, shape: lshape, size: [0.11, 0.065, 0.03, 0.03], color: pink, description: pink L-shaped block,
         distractor: true}
    fixtures: [{name: tray, kind: tray, color: white, description: white tray}]
    steps: [{pick_place_in: {object: red_l, target: tray}}]
  # ---------------------------------------------------------------- door: a crate's hinged front door (revolute)
  - name: open_crate_door
    family: door_open
    fixtures: [{name: crate, kind: door, color: brown, description: crate door}]
    steps: [{open_door: {fixture: crate}}]
  - name: open_grey_crate_door_wide
    family: door_open
    objects:
      - {name: red_block, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red block,
         place: {x: [0.4, 0.46], y: [-0.25, -0.18], yaw: [-0.5, 0.5]}}
    fixtures: [{name: crate, kind: door, color: grey, description: grey crate door}]
    steps: [{open_door: {fixture: crate, angle: 1.2}}]
  - name: close_crate_door
    family: door_close
    fixtures: [{name: crate, kind: door, color: brown, description: crate door}]
    steps: [{close_door: {fixture: crate, angle: 1.2}}]
  - name: close_half_open_door
    family: door_close
    fixtures: [{name: crate, kind: door, color: green, description: green crate door}]
    steps: [{close_door: {fixture: crate, angle: 0.8}}]
  # ---------------------------------------------------------------- knob / dial (revolute, turned by the gripper)
  - name: turn_red_knob
    family: knob
    fixtures:
      - {name: red_knob, kind: knob, color: red, description: red knob}
      - {name: blue_knob, kind: knob, color: blue, description: blue knob}
    steps: [{turn_knob: {fixture: red_knob, turn_rad: 1.2}}]
  - name: turn_blue_dial_back
    family: knob
    fixtures: [{name: dial, kind: knob, color: blue, description: blue dial, joint: 1.0}]
    steps: [{turn_knob: {fixture: dial, turn_rad: -1.2}}]
  - name: turn_dial_then_press_button
    family: knob
    fixtures:
      - {name: dial, kind: knob, color: yellow, description: yellow dial, place: {x: [0.45, 0.58], y: [0.08, 0.22], yaw: [-0.3, 0.3]}}
      - {name: button, kind: button, color: green, description: green button,
         place: {x: [0.45, 0.6], y: [-0.22, -0.08], yaw: [-0.5, 0.5]}}
    steps: [{turn_knob: {fixture: dial, turn_rad: 1.0}}, {press: {button: button}}]
  # ---------------------------------------------------------------- more L-shaped blocks and dials
  - name: put_green_l_block_on_plate
    family: lshape
    objects:
      - {name: green_l, shape: lshape, size: [0.11, 0.065, 0.03, 0.03], color: green, description: green L-shaped block}
      - {name: green_bar, shape: box, size: [0.11, 0.03, 0.03], color: green, description: green bar, distractor: true}
    fixtures: [{name: plate, kind: plate, color: white, description: plate}]
    steps: [{pick_place_on: {object: green_l, target: plate}}]
  - name: lift_orange_l_among_bars
    family: lshape
    objects:
      - {name: orange_l, shape: lshape, size: [0.12, 0.07, 0.03, 0.03], color: orange, description: orange L-shaped block}
      - {name: orange_bar, shape: box, size: [0.12, 0.03, 0.03], color: orange, description: orange bar, distractor: true}
      - {name: purple_l, shape: lshape, size: [0.12, 0.07, 0.03, 0.03], color: purple, description: purple L-shaped block,
         distractor: true}
    steps: [{pick: {object: orange_l, lift_m: 0.15}}]
  - name: turn_green_knob_clockwise
    family: knob
    fixtures:
      - {name: green_knob, kind: knob, color: green, description: green knob}
      - {name: white_knob, kind: knob, color: white, description: white knob}
    steps: [{turn_knob: {fixture: green_knob, turn_rad: -1.3}}]
  - name: turn_purple_dial_far
    family: knob
    fixtures: [{name: dial, kind: knob, color: purple, description: purple dial, joint: -0.6}]
    steps: [{turn_knob: {fixture: dial, turn_rad: 1.7}}]
  - name: turn_dial_then_open_drawer
    family: knob
    fixtures:
      - {name: drawer, kind: drawer, color: white, description: drawer, place: {x: [0.68, 0.72], y: [0.1, 0.16], yaw: [-0.1, 0.1]}}
      - {name: dial, kind: knob, color: orange, description: orange dial, place: {x: [0.45, 0.55], y: [-0.25, -0.12], yaw: [-0.3, 0.3]}}
    steps: [{turn_knob: {fixture: dial, turn_rad: 1.1}}, {open_drawer: {fixture: drawer}}]
