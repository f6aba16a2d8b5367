name: board_over_partition
description: >-
  A board on a long table in front of the robot, to be put down on the same
  table on the other side of a partition 1.08 m tall that stands across the
  table and out in front of it. Neither the straight carry nor one planned
  within a few decimetres of the table clears it: the board goes over it,
  lifted above the robot's shoulders (1.14 m).
robot: bmm17
start:
  base: [0.0, 0.6, 0.0]
scene:
  obstacles:
    - name: table
      shape: {type: box, size: [0.8, 2.4, 0.75]}
      pose: [1.2, 0.0, 0.375, 0, 0, 0]
    - name: partition
      shape: {type: box, size: [1.1, 0.2, 1.08]}
      pose: [1.05, 0.0, 0.54, 0, 0, 0]
objects:
  - name: board
    shape: {type: box, size: [0.3, 0.6, 0.02]}
    # flat on the table, 3 mm above it, its near edge 6 cm over the table's front
    pose: [0.89, 0.6, 0.763, 0, 0, 0]
    grasps:
      # on the near edge, 2 cm in, 0.2 m either side of the middle
      - {name: edge_a, pose: [-0.13, 0.2, 0.0, 1.570796, 0, 1.570796]}
      - {name: edge_b, pose: [-0.13, -0.2, 0.0, 1.570796, 0, 1.570796]}
tasks:
  - name: move_board
    object: board
    agents: {count: 2}
    post:
      - [0.89, -0.6, 0.763, 0, 0, 0]
