# hostile input: a problem file as the mesh
objects:
  - name: ball
    shape: {type: mesh, path: mesh_wrong_type.yaml}
    pose: [1.0, 0.0, 1.0, 0, 0, 0]
    grasps: [{name: top, pose: [0, 0, 0.05, 3.14159, 0, 0]}]
tasks:
  - name: lift
    object: ball
    post: [[1.0, 0.0, 1.2, 0, 0, 0]]
