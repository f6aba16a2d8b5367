name: pr2_board_on_wall
description: >-
  The PR2 picks a board and a drill from the table in front of it, holds the
  board on the wall to its left with one arm and drills the board's right half
  with the other (the attach_board network on the PR2). Both are within reach
  of one arm at the table; the wall needs a base move.
robot: pr2.yaml
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.6, 1.2, 0.7]}
      pose: [0.95, 0.0, 0.35, 0, 0, 0]
    - name: wall
      shape: {type: box, size: [3.0, 0.1, 2.0]}
      pose: [0.6, 1.5, 1.0, 0, 0, 0]
objects:
  - name: board
    shape: {type: box, size: [0.4, 0.3, 0.02]}
    # standing upright on the table, 3 mm above its top, its face (+z) towards -x
    pose: [0.75, 0.25, 0.853, 1.570796, 0, -1.570796]
    grasps:
      # pressed against the face of its left half (object x < 0), fingers vertical
      - {name: face_left, pose: [-0.12, 0.0, 0.035, 0, 3.141593, 0]}
      - {name: face_left_flipped, pose: [-0.12, 0.0, 0.035, 3.141593, 0, 0]}
  - name: drill
    shape: {type: box, size: [0.05, 0.05, 0.2]}
    # lying on the table, its bit (+z) towards +x, its top (+x) up
    pose: [0.75, -0.25, 0.728, 3.141593, -1.570796, 0]
    grasps:
      - {name: body, pose: [0.0, 0.0, -0.03, 0, -1.570796, 0]}
      - {name: body_flipped, pose: [0.0, 0.0, -0.03, -0.707107, 0.0, 0.707107, 0.0]}
tasks:
  - name: pick_part
    object: board
    post:
      - [0.75, 0.25, 1.0, 1.570796, 0, -1.570796]
  - name: pick_tool
    object: drill
    post:
      - [0.75, -0.25, 0.88, 3.141593, -1.570796, 0]
  - name: hold_part
    object: board
    # upright against the wall, 3 mm off it, its face towards the room
    post:
      - [0.6, 1.437, 1.0, 1.570796, 0, 0]
    hold: true
  - name: attach_part
    object: drill
    # free to 10 cm in front of the hole, then straight in: the bit 3 mm from the board
    motion: keyframes
    keyframes:
      - [0.72, 1.224, 0.95, -1.570796, -1.570796, 0]
    post:
      - [0.72, 1.324, 0.95, -1.570796, -1.570796, 0]
relations:
  - {type: immediacy, from: pick_part, to: hold_part}
  - {type: immediacy, from: pick_tool, to: attach_part}
  - {type: concurrence, container: hold_part, embedded: attach_part}
