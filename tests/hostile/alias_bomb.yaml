# hostile input: nested aliases that expand to 10^9 values
description: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
x1: &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]
x2: &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]
x3: &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]
x4: &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
x5: &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]
x6: &a6 [*a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5]
x7: &a7 [*a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6]
x8: &a8 [*a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7]
objects:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: [1.0, 0.0, 1.0, 0, 0, 0]
    grasps: [{name: top, pose: [0, 0, 0.05, 3.14159, 0, 0]}]
tasks:
  - name: lift
    object: ball
    post: [[1.0, 0.0, 1.2, 0, 0, 0]]
