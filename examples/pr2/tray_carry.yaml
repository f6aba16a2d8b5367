name: pr2_tray_carry
description: >-
  The PR2 moves a cup aside on the small table to its front left (one arm's work), then
  carries a tray with both hands to the side table behind its right (both arms
  and the base).
robot: pr2.yaml
defaults:
  lift: 0.1   # the open fingers reach 5 cm below the tray's edges: lift it clear of the table first
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    # narrower than the tray: the hands come from the sides, below the tray's edges
    - name: table
      shape: {type: box, size: [0.6, 0.3, 0.7]}
      pose: [0.95, 0.0, 0.35, 0, 0, 0]
    # low, so that the left forearm passes over it to the tray
    - name: cup_table
      shape: {type: box, size: [0.3, 0.3, 0.5]}
      pose: [0.3, 0.65, 0.25, 0, 0, 0]
    - name: side_table
      shape: {type: box, size: [0.3, 0.6, 0.7]}
      pose: [0.0, -1.75, 0.35, 0, 0, 0]
objects:
  - name: tray
    shape: {type: box, size: [0.3, 0.44, 0.04]}
    # flat on the table, 3 mm above it
    pose: [0.8, 0.0, 0.723, 0, 0, 0]
    grasps:
      # its left and right edges from the sides, fingers vertical
      - {name: left_edge, pose: [0.0, 0.2, 0.0, 1.570796, 0, 0], arm: left}
      - {name: right_edge, pose: [0.0, -0.2, 0.0, -1.570796, 0, 0], arm: right}
  - name: cup
    shape: {type: cylinder, radius: 0.03, length: 0.1}
    pose: [0.3, 0.55, 0.553, 0, 0, 0]
    grasps:
      # from above, around its rim
      - {name: top, pose: [0.0, 0.0, 0.03, 0, 3.141593, 0]}
tasks:
  - name: move_cup
    object: cup
    post:
      - [0.3, 0.7, 0.553, 0, 0, 0]
  - name: carry_tray
    object: tray
    agents: {type: manipulator, count: 2}
    # on the side table, turned with the robot
    post:
      - [0.0, -1.5, 0.723, 0, 0, -1.570796]
relations:
  - {type: precedence, before: move_cup, after: carry_tray}
allowed_contacts:
  - [tray, table]
  - [tray, side_table]
  - [cup, cup_table]
