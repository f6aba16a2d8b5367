name: pr2_two_planks_between_tables
description: >-
  The PR2 moves two planks from the table in front of it to a second table to
  its left, 1.6 m away; either arm may take either plank.
robot: pr2.yaml
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table_a
      shape: {type: box, size: [0.6, 1.0, 0.7]}
      pose: [0.95, 0.0, 0.35, 0, 0, 0]
    - name: table_b
      shape: {type: box, size: [1.0, 0.6, 0.7]}
      pose: [0.0, 1.6, 0.35, 0, 0, 0]
objects:
  - name: plank_1
    shape: {type: box, size: [0.25, 0.06, 0.03]}
    pose: [0.75, 0.2, 0.718, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.005, 0, 3.141593, 0]}
      - {name: top_turned, pose: [0.0, 0.0, 0.005, 0, 3.141593, 3.141593]}
  - name: plank_2
    shape: {type: box, size: [0.25, 0.06, 0.03]}
    pose: [0.75, -0.2, 0.718, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.005, 0, 3.141593, 0]}
      - {name: top_turned, pose: [0.0, 0.0, 0.005, 0, 3.141593, 3.141593]}
tasks:
  - name: move_plank_1
    object: plank_1
    post:
      - [-0.2, 1.4, 0.718, 0, 0, 1.570796]
  - name: move_plank_2
    object: plank_2
    post:
      - [0.2, 1.4, 0.718, 0, 0, 1.570796]
allowed_contacts:
  - [plank_1, table_a]
  - [plank_1, table_b]
  - [plank_2, table_a]
  - [plank_2, table_b]
