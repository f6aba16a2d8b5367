name: regrasp_through_table
description: >-
  The tool of handover_tool moved through a table instead of hand to hand: the
  left arm puts it down anywhere on the table in front of the robot (post_on:
  any of the poses resting on its top), then it is picked up from there, with
  another grasp, and put on the right table.
robot: bmm17
scene:
  obstacles:
    - name: left_table
      shape: {type: box, size: [0.6, 0.5, 0.75]}
      pose: [0.35, 0.85, 0.375, 0, 0, 0]
    - name: right_table
      shape: {type: box, size: [0.6, 0.5, 0.75]}
      pose: [0.35, -0.85, 0.375, 0, 0, 0]
    - name: front_table
      shape: {type: box, size: [0.4, 0.6, 0.7]}
      pose: [0.8, 0.0, 0.35, 0, 0, 0]
objects:
  - name: tool
    shape: {type: box, size: [0.3, 0.04, 0.04]}
    pose: [0.35, 0.75, 0.773, 0, 0, 0]
    grasps:
      - {name: end_a, pose: [-0.09, 0.0, 0.012, 3.141593, 0, 0]}
      - {name: end_b, pose: [0.09, 0.0, 0.012, 3.141593, 0, 0]}
tasks:
  - name: put_down
    object: tool
    post_on: {support: front_table, step: 0.1, turns: 4}
  - name: place_tool
    object: tool
    post:
      - [0.35, -0.75, 0.773, 0, 0, 0]
relations:
  - {type: precedence, before: put_down, after: place_tool}
