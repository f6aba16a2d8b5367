# The task network of the paper's Fig. 2: pick up a board (the part) and a drill
# (the tool) from a table, hold the board against a wall and drill it there.
#
#   pick_part ==immediacy==> hold_part
#   pick_tool --precedence-> attach_part
#   hold_part contains attach_part (concurrence)
#
# Temporal windows: {pick_part, pick_tool}, then {hold_part, attach_part}.
# World frame: z up, the floor at z = 0. The robot starts at the origin facing +x,
# its shoulders 1.14 m high and 1.9 m from the table's near edge: out of the arms'
# reach (about 1 m), so the first tasks need the base.
name: fig2_network
description: Paper Fig. 2 - pick a board and a drill, hold the board on a wall and drill it.
robot: bmm17

start:
  base: [0.0, 0.0, 0.0]          # x [m], y [m], yaw [rad]; the arms start at home

scene:
  obstacles:
    - name: table                # top at 0.75 m, near edge at x = 2.0 m
      shape: {type: box, size: [0.8, 1.2, 0.75]}
      pose: [2.4, 0.0, 0.375, 0.0, 0.0, 0.0]
    - name: wall                 # face at y = 1.5 m, from x = 0.5 m to 3.0 m
      shape: {type: box, size: [2.5, 0.1, 2.0]}
      pose: [1.75, 1.55, 1.0, 0.0, 0.0, 0.0]

objects:
  - name: board                  # lies on the table, overhanging its near edge by 5 cm
    shape: {type: box, size: [0.30, 0.20, 0.03]}
    pose: [2.10, 0.30, 0.765, 0.0, 0.0, 0.0]
    grasps:                      # at the overhanging edge: approach along +x, fingers close on the faces
      - name: edge_a
        pose: [-0.125, -0.05, 0.0, 0.5, 0.5, 0.5, 0.5]
      - name: edge_b
        pose: [-0.125, 0.05, 0.0, 0.5, 0.5, 0.5, 0.5]
  - name: drill                  # stands on the table, its axis along z
    shape: {type: cylinder, radius: 0.035, length: 0.22}
    pose: [2.15, -0.30, 0.86, 0.0, 0.0, 0.0]
    grasps:
      - name: handle_x           # approach along the drill's x axis
        pose: [0.0, 0.0, 0.03, 0.0, 1.5707963267948966, 0.0]
      - name: handle_y           # approach along the drill's y axis
        pose: [0.0, 0.0, 0.03, -0.5, -0.5, -0.5, 0.5]

tasks:
  - name: pick_part              # pre left out: wherever the board is (its initial pose)
    object: board
    agents: {type: manipulator, count: 1}
    post: &board_up              # lifted 15 cm, or lifted and drawn back 10 cm
      - [2.10, 0.30, 0.915, 0.0, 0.0, 0.0]
      - [2.00, 0.30, 0.915, 0.0, 0.0, 0.0]
  - name: pick_tool
    object: drill
    post: &drill_up
      - [2.15, -0.30, 1.01, 0.0, 0.0, 0.0]
  - name: hold_part              # takes the board over from pick_part and holds it on the wall
    object: board
    pre: *board_up
    post:                        # flat on the wall: the board's z axis points away from the wall
      - [1.60, 1.485, 1.10, 1.5707963267948966, 0.0, 0.0]
    hold: true                   # keeps holding while attach_part runs
  - name: attach_part            # the drill's tip on the board, its axis into the wall
    object: drill
    pre: *drill_up
    post:
      - [1.70, 1.36, 1.10, -1.5707963267948966, 0.0, 0.0]

relations:
  - {type: immediacy, from: pick_part, to: hold_part}
  - {type: precedence, before: pick_tool, after: attach_part}
  - {type: concurrence, container: hold_part, embedded: attach_part}

allowed_contacts:                # resting on the table, held on the wall, drilled
  - [board, table]
  - [drill, table]
  - [board, wall]
  - [board, drill]
