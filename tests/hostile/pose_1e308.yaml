# hostile input: a position of 1e308 m
objects:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: [1.0e308, 0.0, 1.0, 0, 0, 0]
    grasps: [{name: top, pose: [0, 0, 0.05, 3.14159, 0, 0]}]
tasks:
  - name: lift
    object: ball
    post: [[1.0, 0.0, 1.2, 0, 0, 0]]
