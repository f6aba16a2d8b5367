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
# reach (about 1 m), so the first tasks need the base. The gripper's fingers are
# 9 cm apart: the board (6 cm wide) and the drill (7 cm) fit between them.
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
  - name: board                  # a plank lying on the table, its long axis along x
    shape: {type: box, size: [0.40, 0.06, 0.03]}
    pose: [2.15, 0.30, 0.765, 0.0, 0.0, 0.0]
    grasps:                      # from above its top face, near either end; the fingers (the
      - name: end_a              # gripper's y axis) close across the plank's 6 cm width
        pose: [-0.13, 0.0, 0.01, 0.0, 3.141592653589793, 0.0]
      - name: end_b
        pose: [0.13, 0.0, 0.01, 0.0, 3.141592653589793, 0.0]
  - name: drill                  # stands on the table, its axis (and tip) along z
    shape: {type: cylinder, radius: 0.035, length: 0.22}
    pose: [2.15, -0.30, 0.86, 0.0, 0.0, 0.0]
    grasps:
      - name: handle_x           # around the handle, approaching along the drill's x axis
        pose: [0.0, 0.0, 0.03, 0.0, 1.5707963267948966, 0.0]
      - name: handle_y           # around the handle, approaching along the drill's y axis
        pose: [0.0, 0.0, 0.03, -0.5, -0.5, -0.5, 0.5]

tasks:
  - name: pick_part              # pre left out: wherever the board is (its initial pose)
    object: board
    agents: {type: manipulator, count: 1}
    post: &board_up              # lifted 15 cm, or lifted and drawn back 10 cm
      - [2.15, 0.30, 0.915, 0.0, 0.0, 0.0]
      - [2.05, 0.30, 0.915, 0.0, 0.0, 0.0]
  - name: pick_tool
    object: drill
    post: &drill_up
      - [2.15, -0.30, 1.01, 0.0, 0.0, 0.0]
  - name: hold_part              # takes the board over from pick_part and holds it on the wall
    object: board
    pre: *board_up
    post:                        # flat on the wall, 1 m high: the board's z axis points away from it
      - [1.60, 1.485, 1.0, 1.5707963267948966, 0.0, 0.0]
    hold: true                   # keeps holding while attach_part runs
  - name: attach_part            # the drill's tip on the board's middle, its axis into the wall
    object: drill
    pre: *drill_up
    post:
      - [1.60, 1.36, 1.0, -1.5707963267948966, 0.0, 0.0]

relations:
  - {type: immediacy, from: pick_part, to: hold_part}
  - {type: precedence, before: pick_tool, after: attach_part}
  - {type: concurrence, container: hold_part, embedded: attach_part}

allowed_contacts:                # resting on the table, held on the wall, drilled
  - [board, table]
  - [drill, table]
  - [board, wall]
  - [board, drill]
