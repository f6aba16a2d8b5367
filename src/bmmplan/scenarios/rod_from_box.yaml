name: rod_from_box
description: >-
  Pull a long rod part-way out of a box with one arm and the base, take it with
  both arms and pull it out completely, lift it, carry it to another table and
  put it down (the paper's Task 2, 5 subtasks). Each arm has its own grasp on
  the exposed part of the rod, the box's walls block every other way out, and
  the second table is 2 m away: the carry needs both arms and the base.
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
    - name: table_2
      shape: {type: box, size: [0.8, 0.8, 0.75]}
      pose: [1.85, -2.0, 0.375, 0, 0, 0]
objects:
  - name: rod
    shape: {type: cylinder, radius: 0.02, length: 0.9}
    # along +x, its far end in the box, 0.25 m sticking out towards the robot
    pose: [2.25, 0.0, 0.786, 0, 1.5707963, 0]
    grasps:
      # from above, fingers across the rod: 2 cm from its near end (right arm only) ...
      - {name: near_end, pose: [0.0, 0.0, -0.43, 0, 1.5707963, 0], arm: right}
      - {name: near_end_flipped, pose: [0.0, 0.0, -0.43, 0, 1.5707963, 3.1415927], arm: right}
      # ... and 0.18 m further along (left arm only): room for both wrists side by side
      - {name: middle, pose: [0.0, 0.0, -0.25, 0, 1.5707963, 0], arm: left}
      - {name: middle_flipped, pose: [0.0, 0.0, -0.25, 0, 1.5707963, 3.1415927], arm: left}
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
