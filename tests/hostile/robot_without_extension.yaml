# hostile input: robot names a path without .yaml
robot: rob/agents
objects:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: [1.0, 0.0, 1.0, 0, 0, 0]
    grasps: [{name: top, pose: [0, 0, 0.05, 3.14159, 0, 0]}]
tasks:
  - name: lift
    object: ball
    post: [[1.0, 0.0, 1.2, 0, 0, 0]]
