name: long_part
description: >-
  Pick a long part and a drill, hold the part on the wall, drill at its right
  end, move the base while holding it, drill in the centre, move again, drill at
  its left end (the paper's Task 1, 8 subtasks). The robot starts 2 m from the
  table, the part can only be taken by its right end with the right arm, and no
  single base pose reaches all three holes: the base must move while the right
  arm keeps the part still on the wall.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.8, 1.6, 0.75]}
      pose: [2.4, -0.5, 0.375, 0, 0, 0]
    - name: wall
      shape: {type: box, size: [3.4, 0.1, 2.0]}
      pose: [1.5, 2.05, 1.0, 0, 0, 0]
objects:
  - name: part
    shape: {type: box, size: [1.2, 0.15, 0.02]}
    # standing on its long edge on the table, 3 mm above it, its face (+z) towards -x
    pose: [2.15, -0.6, 0.828, 1.5707963, 0, -1.5707963]
    grasps:
      # pressed against the face near its right end (object x = +0.5), fingers along the part
      - {name: face_right_end, pose: [0.5, 0.0, 0.035, 0.7071068, 0.7071068, 0.0, 0.0], arm: right}
      - {name: face_right_end_flipped, pose: [0.5, 0.0, 0.035, 0.7071068, -0.7071068, 0.0, 0.0], arm: right}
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
    # upright against the wall, 3 mm off it, from x = 0.95 to 2.15, the robot
    # standing in front of its right end
    post:
      - [1.55, 1.987, 1.05, 1.5707963, 0, 0]
    base_post:
      - [1.95, 1.25, 1.5707963]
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
    base_post:
      - [1.78, 1.25, 1.5707963]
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
    base_post:
      - [1.55, 1.25, 1.5707963]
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
