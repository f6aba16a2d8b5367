name: task1_long_part
description: >-
  The paper's Task 1 in a workshop (8 subtasks): pick a long part and a drill,
  hold the part on the wall, drill at its right end, move the base while
  holding the part still, drill in the centre, move again, drill at its left
  end. Either arm may take the part (by its right end: a hole is drilled at
  its left end) and either arm the drill; no single base pose reaches all
  three holes. The network offers where the base may stand at the wall (a row
  of stops 0.75 m from it, every 15 cm along the part, for the hold and for
  each move of the base while the part stays still), not which stop. The room
  holds 15 obstacles, 13 of them within reach of the work: the table with a
  toolbox on it, a shelving unit, a cabinet and a workbench, a wall with two
  conduits beside the part's ends, a tool rack, a wall shelf above it, a pipe
  and a junction box, and a column; a stool and a bin stand farther off. The
  part must go onto the wall between the conduits, a narrow gap, so
  assignments the spatial check
  accepts at their key frames can still fail in motion.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.8, 1.6, 0.75]}
      pose: [2.4, -0.5, 0.375, 0, 0, 0]
    - name: toolbox
      shape: {type: box, size: [0.3, 0.25, 0.2]}
      pose: [2.6, 0.1, 0.85, 0, 0, 0]
    - name: shelving
      shape: {type: box, size: [0.45, 1.6, 1.8]}
      pose: [3.3, -0.5, 0.9, 0, 0, 0]
    - name: wall
      shape: {type: box, size: [4.4, 0.1, 2.4]}
      pose: [1.3, 2.05, 1.2, 0, 0, 0]
    - name: conduit_left
      shape: {type: cylinder, radius: 0.025, length: 2.4}
      pose: [0.82, 1.975, 1.2, 0, 0, 0]
    - name: conduit_right
      shape: {type: cylinder, radius: 0.025, length: 2.4}
      pose: [2.28, 1.975, 1.2, 0, 0, 0]
    - name: tool_rack
      shape: {type: box, size: [0.8, 0.03, 0.6]}
      pose: [0.1, 1.985, 1.4, 0, 0, 0]
    - name: wall_shelf
      shape: {type: box, size: [1.2, 0.26, 0.03]}
      pose: [1.55, 1.87, 1.7, 0, 0, 0]
    - name: pipe
      shape: {type: cylinder, radius: 0.04, length: 4.4}
      pose: [1.3, 1.94, 1.95, 0, 1.5707963, 0]
    - name: junction_box
      shape: {type: box, size: [0.2, 0.1, 0.26]}
      pose: [2.6, 1.95, 1.25, 0, 0, 0]
    - name: cabinet
      shape: {type: box, size: [0.5, 0.55, 1.0]}
      pose: [3.05, 1.72, 0.5, 0, 0, 0]
    - name: workbench
      shape: {type: box, size: [0.9, 0.6, 0.9]}
      pose: [-0.05, 1.7, 0.45, 0, 0, 0]
    - name: column
      shape: {type: cylinder, radius: 0.15, length: 2.4}
      pose: [0.3, 1.0, 1.2, 0, 0, 0]
    - name: stool
      shape: {type: cylinder, radius: 0.18, length: 0.6}
      pose: [0.5, -1.6, 0.3, 0, 0, 0]
    - name: bin
      shape: {type: cylinder, radius: 0.2, length: 0.5}
      pose: [-0.4, -1.0, 0.25, 0, 0, 0]
objects:
  - name: part
    shape: {type: box, size: [1.2, 0.15, 0.02]}
    # standing on its long edge on the table, 3 mm above it, its face (+z) towards -x
    pose: [2.15, -0.6, 0.828, 1.5707963, 0, -1.5707963]
    grasps:
      # pressed against the face near its right end (object x = +0.5), fingers along
      # the part, by either arm; its left end has a hole where a hand would hold it
      - {name: face_right_end, pose: [0.5, 0.0, 0.035, 0.7071068, 0.7071068, 0.0, 0.0]}
      - {name: face_right_end_flipped, pose: [0.5, 0.0, 0.035, 0.7071068, -0.7071068, 0.0, 0.0]}
  - name: drill
    shape: {type: box, size: [0.05, 0.05, 0.2]}
    # lying on the table, its bit (+z) towards +x, its top (+x) up
    pose: [2.15, 0.15, 0.778, 3.1415927, -1.5707963, 0]
    grasps:
      - {name: body, pose: [0.0, 0.0, -0.03, 0, -1.5707963, 0]}
      - {name: body_flipped, pose: [0.0, 0.0, -0.03, -0.7071068, 0.0, 0.7071068, 0.0]}
tasks:
  - name: pick_part
    object: part
    post:
      - [2.15, -0.6, 0.978, 1.5707963, 0, -1.5707963]
  - name: pick_tool
    object: drill
    post:
      - [2.15, 0.15, 0.93, 3.1415927, -1.5707963, 0]
  - name: hold_part
    object: part
    # upright against the wall between the conduits, 3 mm off it, from x = 0.95 to 2.15
    post:
      - [1.55, 1.987, 1.05, 1.5707963, 0, 0]
    # where the base may stop: facing the wall 0.75 m from it, every 15 cm along the part (x, y, yaw)
    base_post: &stops
      - [0.95, 1.25, 1.5707963]
      - [1.1, 1.25, 1.5707963]
      - [1.25, 1.25, 1.5707963]
      - [1.4, 1.25, 1.5707963]
      - [1.55, 1.25, 1.5707963]
      - [1.7, 1.25, 1.5707963]
      - [1.85, 1.25, 1.5707963]
      - [2.0, 1.25, 1.5707963]
      - [2.15, 1.25, 1.5707963]
    hold: true
  - name: drill_right
    object: drill
    # free to 10 cm in front of the hole, straight in (bit 3 mm from the face), straight out
    motion: keyframes
    keyframes:
      - [1.9, 1.774, 1.05, -1.5707963, -1.5707963, 0]
      - [1.9, 1.874, 1.05, -1.5707963, -1.5707963, 0]
    post:
      - [1.9, 1.774, 1.05, -1.5707963, -1.5707963, 0]
  - name: shift_1
    object: part
    motion: still
    post:
      - [1.55, 1.987, 1.05, 1.5707963, 0, 0]
    base_post: *stops
    hold: true
  - name: drill_centre
    object: drill
    motion: keyframes
    keyframes:
      - [1.5, 1.774, 1.05, -1.5707963, -1.5707963, 0]
      - [1.5, 1.874, 1.05, -1.5707963, -1.5707963, 0]
    post:
      - [1.5, 1.774, 1.05, -1.5707963, -1.5707963, 0]
  - name: shift_2
    object: part
    motion: still
    post:
      - [1.55, 1.987, 1.05, 1.5707963, 0, 0]
    base_post: *stops
    hold: true
  - name: drill_left
    object: drill
    motion: keyframes
    keyframes:
      - [1.05, 1.774, 1.05, -1.5707963, -1.5707963, 0]
      - [1.05, 1.874, 1.05, -1.5707963, -1.5707963, 0]
    post:
      - [1.05, 1.774, 1.05, -1.5707963, -1.5707963, 0]
relations:
  - {type: immediacy, from: pick_part, to: hold_part}
  - {type: immediacy, from: pick_tool, to: drill_right}
  - {type: concurrence, container: hold_part, embedded: drill_right}
  - {type: immediacy, from: hold_part, to: shift_1}
  - {type: immediacy, from: drill_right, to: drill_centre}
  - {type: concurrence, container: shift_1, embedded: drill_centre}
  - {type: immediacy, from: shift_1, to: shift_2}
  - {type: immediacy, from: drill_centre, to: drill_left}
  - {type: concurrence, container: shift_2, embedded: drill_left}
