name: fig1_attach_board
description: >-
  The paper's Fig. 1/2 example in a workshop: pick a board and a drill from a
  cluttered table, hold the board on the wall and drill it (4 subtasks).
  Either arm may take either object; holding the board with the right arm and
  drilling its right half with the left arm crosses the arms (the paper's Fig.
  1b). No base pose is given. The room holds 15 obstacles, 13 of them within
  reach of the work: the work table with a vise and a toolbox on it, a
  shelving unit behind it, a cabinet beside the wall, a tool rack, a hook
  rail, a pipe, a junction box and a wall shelf on the wall, a column and a
  stool; a workbench and a bin stand farther off. The drill lies between the
  toolbox and the vise, and the board's carry to the wall passes under the
  wall shelf and beside the cabinet, a narrow way: assignments the spatial
  check accepts at their key frames can still fail in motion (the search then
  backs up, since the arm that picked the board must hold it).
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.8, 1.2, 0.75]}
      pose: [2.4, 0.0, 0.375, 0, 0, 0]
    - name: vise
      shape: {type: box, size: [0.16, 0.14, 0.16]}
      pose: [2.3, -0.06, 0.83, 0, 0, 0]
    - name: toolbox
      shape: {type: box, size: [0.36, 0.18, 0.2]}
      pose: [2.35, -0.47, 0.85, 0, 0, 0]
    - name: shelving
      shape: {type: box, size: [0.45, 1.4, 1.8]}
      pose: [3.3, 0.0, 0.9, 0, 0, 0]
    - name: wall
      shape: {type: box, size: [4.4, 0.1, 2.4]}
      pose: [1.3, 2.05, 1.2, 0, 0, 0]
    - name: tool_rack
      shape: {type: box, size: [0.8, 0.03, 0.6]}
      pose: [2.55, 1.985, 1.4, 0, 0, 0]
    - name: hook_rail
      shape: {type: box, size: [0.7, 0.08, 0.03]}
      pose: [2.55, 1.93, 1.22, 0, 0, 0]
    - name: pipe
      shape: {type: cylinder, radius: 0.04, length: 4.4}
      pose: [1.3, 1.94, 1.9, 0, 1.5707963, 0]
    - name: junction_box
      shape: {type: box, size: [0.2, 0.1, 0.26]}
      pose: [0.85, 1.95, 1.15, 0, 0, 0]
    - name: wall_shelf
      shape: {type: box, size: [0.9, 0.28, 0.03]}
      pose: [1.4, 1.86, 1.62, 0, 0, 0]
    - name: cabinet
      shape: {type: box, size: [0.5, 0.55, 1.0]}
      pose: [2.45, 1.72, 0.5, 0, 0, 0]
    - name: workbench
      shape: {type: box, size: [1.0, 0.6, 0.9]}
      pose: [-0.1, 1.7, 0.45, 0, 0, 0]
    - name: column
      shape: {type: cylinder, radius: 0.15, length: 2.4}
      pose: [0.7, 0.95, 1.2, 0, 0, 0]
    - name: stool
      shape: {type: cylinder, radius: 0.18, length: 0.6}
      pose: [1.3, -0.95, 0.3, 0, 0, 0]
    - name: bin
      shape: {type: cylinder, radius: 0.2, length: 0.5}
      pose: [-0.3, -1.0, 0.25, 0, 0, 0]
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
    # lying on the table between the vise and the toolbox, its bit (+z) towards +x, its top (+x) up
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
