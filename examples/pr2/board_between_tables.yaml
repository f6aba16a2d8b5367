name: pr2_board_between_tables
description: >-
  The PR2 moves a plank from the table in front of it to a second table to its
  left, 1.6 m away: a pick from above with either arm, a drive, and a place.
  The kind of job the PR2's pick-and-place domains are first tried on.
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
  - name: plank
    shape: {type: box, size: [0.25, 0.06, 0.03]}
    # lying on table_a, 3 mm above it
    pose: [0.75, 0.0, 0.718, 0, 0, 0]
    grasps:
      # from above, the fingers closing across its 6 cm width
      - {name: top, pose: [0.0, 0.0, 0.005, 0, 3.141593, 0]}
      - {name: top_turned, pose: [0.0, 0.0, 0.005, 0, 3.141593, 3.141593]}
tasks:
  - name: move_plank
    object: plank
    post:
      - [0.0, 1.4, 0.718, 0, 0, 1.570796]
allowed_contacts:
  - [plank, table_a]
  - [plank, table_b]
