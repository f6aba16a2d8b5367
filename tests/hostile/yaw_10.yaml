# hostile input: a base_post yaw of 10 rad
objects:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: [1.0, 0.0, 1.0, 0, 0, 0]
    grasps: [{name: top, pose: [0, 0, 0.05, 3.14159, 0, 0]}]
tasks:
  - name: lift
    object: ball
    motion: still
    pre: [[1.0, 0.0, 1.2, 0, 0, 0]]
    base_post: [[0.5, 0.0, 10.0]]
    post: [[1.0, 0.0, 1.2, 0, 0, 0]]
