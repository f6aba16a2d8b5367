name: task2_rod_from_box
description: >-
  The paper's Task 2 in a workshop (5 subtasks): pull a long rod part-way out
  of a box with one arm, take it with both arms and pull it out completely,
  lift it, carry it to another table 2 m away and put it down. Either arm may
  take either of the rod's two grasps on its exposed part (the one farther in
  lies in the box's mouth until the rod is pulled); the box's walls block
  every other way out, and the carry needs both arms and the base. No base
  pose is given. The room holds 16 obstacles, 15 of them within reach of the
  work: two tables, the box's five walls, a vise beside the box's mouth, a
  wall with a tool rack, a pipe and a junction box, a shelving unit, a cabinet
  beside the second table and a trolley; a column stands farther off. The vise
  leaves a narrow gap beside the rod's exposed end, so assignments the spatial
  check accepts at their key frames can still fail in motion.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.8, 1.0, 0.75]}
      pose: [2.4, 0.0, 0.375, 0, 0, 0]
    # the box: a channel along x, open towards the robot (-x), closed at +x
    - name: box_bottom
      shape: {type: box, size: [0.7, 0.14, 0.01]}
      pose: [2.4, 0.0, 0.758, 0, 0, 0]
    - name: box_top
      shape: {type: box, size: [0.7, 0.14, 0.01]}
      pose: [2.4, 0.0, 0.868, 0, 0, 0]
    - name: box_left
      shape: {type: box, size: [0.7, 0.01, 0.12]}
      pose: [2.4, 0.065, 0.813, 0, 0, 0]
    - name: box_right
      shape: {type: box, size: [0.7, 0.01, 0.12]}
      pose: [2.4, -0.065, 0.813, 0, 0, 0]
    - name: box_end
      shape: {type: box, size: [0.01, 0.14, 0.12]}
      pose: [2.755, 0.0, 0.813, 0, 0, 0]
    - name: vise
      shape: {type: box, size: [0.16, 0.14, 0.16]}
      pose: [2.12, 0.27, 0.83, 0, 0, 0]
    - name: wall
      shape: {type: box, size: [0.1, 4.4, 2.4]}
      pose: [3.4, -0.9, 1.2, 0, 0, 0]
    - name: tool_rack
      shape: {type: box, size: [0.03, 0.9, 0.55]}
      pose: [3.335, 0.2, 1.45, 0, 0, 0]
    - name: pipe
      shape: {type: cylinder, radius: 0.04, length: 4.4}
      pose: [3.31, -0.9, 1.9, 1.5707963, 0, 0]
    - name: junction_box
      shape: {type: box, size: [0.1, 0.2, 0.26]}
      pose: [3.3, -0.6, 1.2, 0, 0, 0]
    - name: shelving
      shape: {type: box, size: [0.45, 1.0, 1.8]}
      pose: [3.1, -1.25, 0.9, 0, 0, 0]
    - name: table_2
      shape: {type: box, size: [0.8, 0.8, 0.75]}
      pose: [1.85, -2.0, 0.375, 0, 0, 0]
    - name: cabinet
      shape: {type: box, size: [0.5, 0.6, 1.0]}
      pose: [2.6, -2.05, 0.5, 0, 0, 0]
    - name: column
      shape: {type: cylinder, radius: 0.15, length: 2.4}
      pose: [-0.2, -1.3, 1.2, 0, 0, 0]
    - name: trolley
      shape: {type: box, size: [0.6, 0.4, 0.8]}
      pose: [0.4, 1.1, 0.4, 0, 0, 0]
objects:
  - name: rod
    shape: {type: cylinder, radius: 0.02, length: 0.9}
    # along +x, its far end in the box, 0.25 m sticking out towards the robot
    pose: [2.25, 0.0, 0.786, 0, 1.5707963, 0]
    grasps:
      # from above, fingers across the rod: 2 cm from its near end ...
      - {name: near_end, pose: [0.0, 0.0, -0.43, 0, 1.5707963, 0]}
      - {name: near_end_flipped, pose: [0.0, 0.0, -0.43, 0, 1.5707963, 3.1415927]}
      # ... and 0.22 m further along (at the box's mouth until the rod is pulled):
      # room for both wrists side by side
      - {name: middle, pose: [0.0, 0.0, -0.21, 0, 1.5707963, 0]}
      - {name: middle_flipped, pose: [0.0, 0.0, -0.21, 0, 1.5707963, 3.1415927]}
tasks:
  - name: pull_partway
    object: rod
    # 0.25 m out: 0.4 m stays in the box
    motion: linear
    post:
      - [2.0, 0.0, 0.786, 0, 1.5707963, 0]
  - name: pull_out
    object: rod
    agents: {count: 2}
    motion: linear
    post:
      - [1.3, 0.0, 0.786, 0, 1.5707963, 0]
  - name: lift
    object: rod
    agents: {count: 2}
    motion: linear
    post:
      - [1.3, 0.0, 0.936, 0, 1.5707963, 0]
  - name: carry
    object: rod
    agents: {count: 2}
    post:
      - [1.55, -2.0, 0.936, 0, 1.5707963, 0]
  - name: place
    object: rod
    agents: {count: 2}
    motion: linear
    # on the second table, 3 mm above it (its near end overhangs the edge)
    post:
      - [1.55, -2.0, 0.773, 0, 1.5707963, 0]
relations:
  - {type: immediacy, from: pull_partway, to: pull_out}
  - {type: immediacy, from: pull_out, to: lift}
  - {type: immediacy, from: lift, to: carry}
  - {type: immediacy, from: carry, to: place}
