name: sort_parts
description: >-
  Sort four parts from one table into two trays, the left-hand parts into the
  left tray with the left arm and the right-hand parts into the right tray with
  the right arm (a scenario where parallel arms matter). Everything is within
  reach of the start, so the base never moves; each part can be taken only by
  the arm on its side, and each arm's second part waits for its first: the two
  arms' tasks share no agent, object or relation, so they run at the same time.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.5, 1.4, 0.6]}
      pose: [0.8, 0.0, 0.3, 0, 0, 0]
    # two trays on the table: a floor and four walls 4 cm high
    - {name: tray_left_floor, shape: {type: box, size: [0.3, 0.2, 0.01]}, pose: [0.72, 0.48, 0.605, 0, 0, 0]}
    - {name: tray_left_near, shape: {type: box, size: [0.01, 0.2, 0.04]}, pose: [0.565, 0.48, 0.62, 0, 0, 0]}
    - {name: tray_left_far, shape: {type: box, size: [0.01, 0.2, 0.04]}, pose: [0.875, 0.48, 0.62, 0, 0, 0]}
    - {name: tray_left_out, shape: {type: box, size: [0.3, 0.01, 0.04]}, pose: [0.72, 0.585, 0.62, 0, 0, 0]}
    - {name: tray_left_in, shape: {type: box, size: [0.3, 0.01, 0.04]}, pose: [0.72, 0.375, 0.62, 0, 0, 0]}
    - {name: tray_right_floor, shape: {type: box, size: [0.3, 0.2, 0.01]}, pose: [0.72, -0.48, 0.605, 0, 0, 0]}
    - {name: tray_right_near, shape: {type: box, size: [0.01, 0.2, 0.04]}, pose: [0.565, -0.48, 0.62, 0, 0, 0]}
    - {name: tray_right_far, shape: {type: box, size: [0.01, 0.2, 0.04]}, pose: [0.875, -0.48, 0.62, 0, 0, 0]}
    - {name: tray_right_out, shape: {type: box, size: [0.3, 0.01, 0.04]}, pose: [0.72, -0.585, 0.62, 0, 0, 0]}
    - {name: tray_right_in, shape: {type: box, size: [0.3, 0.01, 0.04]}, pose: [0.72, -0.375, 0.62, 0, 0, 0]}
objects:
  # upright blocks standing on the table, 3 mm above it; taken from the top
  - name: part_l1
    shape: {type: box, size: [0.04, 0.04, 0.1]}
    pose: [0.65, 0.17, 0.653, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 0], arm: left}
      - {name: top_turned, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 1.5707963], arm: left}
  - name: part_l2
    shape: {type: box, size: [0.04, 0.04, 0.1]}
    pose: [0.8, 0.2, 0.653, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 0], arm: left}
      - {name: top_turned, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 1.5707963], arm: left}
  - name: part_r1
    shape: {type: box, size: [0.04, 0.04, 0.1]}
    pose: [0.65, -0.17, 0.653, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 0], arm: right}
      - {name: top_turned, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 1.5707963], arm: right}
  - name: part_r2
    shape: {type: box, size: [0.04, 0.04, 0.1]}
    pose: [0.8, -0.2, 0.653, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 0], arm: right}
      - {name: top_turned, pose: [0.0, 0.0, 0.02, 3.1415927, 0, 1.5707963], arm: right}
tasks:
  # each into its tray, 3 mm above the tray's floor
  - {name: sort_l1, object: part_l1, post: [[0.64, 0.48, 0.663, 0, 0, 0]]}
  - {name: sort_l2, object: part_l2, post: [[0.8, 0.48, 0.663, 0, 0, 0]]}
  - {name: sort_r1, object: part_r1, post: [[0.64, -0.48, 0.663, 0, 0, 0]]}
  - {name: sort_r2, object: part_r2, post: [[0.8, -0.48, 0.663, 0, 0, 0]]}
relations:
  - {type: precedence, before: sort_l1, after: sort_l2}
  - {type: precedence, before: sort_r1, after: sort_r2}
