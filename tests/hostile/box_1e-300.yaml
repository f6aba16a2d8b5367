# hostile input: a box side of 1e-300 m
objects:
  - name: ball
    shape: {type: box, size: [0.1, 1.0e-300, 0.1]}
    pose: [1.0, 0.0, 1.0, 0, 0, 0]
    grasps: [{name: top, pose: [0, 0, 0.05, 3.14159, 0, 0]}]
tasks:
  - name: lift
    object: ball
    post: [[1.0, 0.0, 1.2, 0, 0, 0]]
