name: board_cabinet_to_table
description: >-
  A 1.0 m board lies on a 1.30 m cabinet; both arms lift it by its ends and
  carry it to a table behind the robot's left, where it ends lying flat. The
  straight two-arm carry runs the base into the cabinet: the carry has to plan.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: cabinet
      shape: {type: box, size: [0.5, 0.8, 1.3]}
      pose: [1.05, 0.0, 0.65, 0, 0, 0]
    - name: table
      shape: {type: box, size: [0.8, 1.2, 0.75]}
      pose: [-0.6, 1.9, 0.375, 0, 0, 0]
objects:
  - name: board
    shape: {type: box, size: [0.3, 1.0, 0.02]}
    # flat on the cabinet, 3 mm above it, its long axis along y, its near edge
    # (object -x) 6 cm over the cabinet's front
    pose: [0.89, 0.0, 1.313, 0, 0, 0]
    grasps:
      # on the near edge, 2 cm in, 0.3 m either side of the middle: the gripper
      # pointing across the board (object +x), fingers across its thickness
      - {name: edge_a, pose: [-0.13, 0.3, 0.0, 1.570796, 0, 1.570796]}
      - {name: edge_b, pose: [-0.13, -0.3, 0.0, 1.570796, 0, 1.570796]}
tasks:
  - name: carry_board
    object: board
    agents: {count: 2}
    post:
      # flat on the table, 3 mm above it, its long axis along x, its grasped
      # edge 6 cm over the table's edge
      - [-0.6, 1.39, 0.763, 0, 0, 1.570796]
