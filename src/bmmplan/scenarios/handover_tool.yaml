name: handover_tool
description: >-
  Pass a tool from one hand to the other. The robot stands between two side
  tables; the tool lies on the left one, out of the right arm's reach, and must
  go to a spot on the right one, out of the left arm's reach. The left arm picks
  it up, hands it over to the right arm in front of the robot (a pose the
  planner finds where both arms reach it, uncrossed), and the right arm puts it
  down. The base need not move.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: left_table
      shape: {type: box, size: [0.6, 0.5, 0.75]}
      pose: [0.35, 0.85, 0.375, 0, 0, 0]
    - name: right_table
      shape: {type: box, size: [0.6, 0.5, 0.75]}
      pose: [0.35, -0.85, 0.375, 0, 0, 0]
objects:
  - name: tool
    shape: {type: box, size: [0.3, 0.04, 0.04]}
    # lying along x on the left table, 3 mm above its top
    pose: [0.35, 0.75, 0.773, 0, 0, 0]
    grasps:
      # from above at either end, fingers across its width, 1.2 cm above its axis
      - {name: end_a, pose: [-0.09, 0.0, 0.012, 3.141593, 0, 0]}
      - {name: end_b, pose: [0.09, 0.0, 0.012, 3.141593, 0, 0]}
tasks:
  - name: pick_tool
    object: tool
    post:
      - [0.35, 0.75, 0.92, 0, 0, 0]
  - name: pass_tool
    object: tool
    motion: handover
  - name: place_tool
    object: tool
    post:
      - [0.35, -0.75, 0.773, 0, 0, 0]
relations:
  - {type: immediacy, from: pick_tool, to: pass_tool}
  - {type: immediacy, from: pass_tool, to: place_tool}
