name: attach_board
description: >-
  Pick a board and a drill from a table, hold the board on the wall and drill
  it (the paper's Fig. 1/2 network). The robot starts 2 m from the table, so the
  base is needed; the board can only be held by its left half, so holding it
  with the right arm and drilling its right half with the left arm crosses the
  arms into collision (the paper's Fig. 1b).
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.8, 1.2, 0.75]}
      pose: [2.4, 0.0, 0.375, 0, 0, 0]
    - name: wall
      shape: {type: box, size: [3.0, 0.1, 2.0]}
      pose: [1.5, 2.05, 1.0, 0, 0, 0]
objects:
  - name: board
    shape: {type: box, size: [0.4, 0.3, 0.02]}
    # standing upright on the table, 3 mm above its top, its face (+z) towards -x
    pose: [2.15, 0.25, 0.903, 1.570796, 0, -1.570796]
    grasps:
      # pressed against the face of its left half (object x < 0), fingers vertical
      - {name: face_left, pose: [-0.12, 0.0, 0.035, 0, 3.141593, 0]}
      - {name: face_left_flipped, pose: [-0.12, 0.0, 0.035, 3.141593, 0, 0]}
  - name: drill
    shape: {type: box, size: [0.05, 0.05, 0.2]}
    # lying on the table, its bit (+z) towards +x, its top (+x) up
    pose: [2.15, -0.25, 0.778, 3.141593, -1.570796, 0]
    grasps:
      # around its body from the top side, fingers across its width
      - {name: body, pose: [0.0, 0.0, -0.03, 0, -1.570796, 0]}
      - {name: body_flipped, pose: [0.0, 0.0, -0.03, -0.707107, 0.0, 0.707107, 0.0]}
tasks:
  - name: pick_part
    object: board
    post:
      - [2.15, 0.25, 1.05, 1.570796, 0, -1.570796]
  - name: pick_tool
    object: drill
    post:
      - [2.15, -0.25, 0.93, 3.141593, -1.570796, 0]
  - name: hold_part
    object: board
    # upright against the wall, 3 mm off it, its face towards the room
    post:
      - [1.5, 1.987, 1.05, 1.570796, 0, 0]
    hold: true
  - name: attach_part
    object: drill
    # free to 10 cm in front of the hole, then straight in: the bit 3 mm from
    # the board's face, at the right half of the board, pointing into the wall
    motion: keyframes
    keyframes:
      - [1.62, 1.774, 1.0, -1.570796, -1.570796, 0]
    post:
      - [1.62, 1.874, 1.0, -1.570796, -1.570796, 0]
relations:
  - {type: immediacy, from: pick_part, to: hold_part}
  - {type: immediacy, from: pick_tool, to: attach_part}
  - {type: concurrence, container: hold_part, embedded: attach_part}
