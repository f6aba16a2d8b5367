name: box_assembly
description: >-
  Pick a box and place it on the work table, open its lid and put the lid
  aside, take a part out of the box and place it outside, pick a small part and
  assemble it onto the first, seat it with a hammer and put the hammer down (the
  paper's Task 3, 12 subtasks). The lid and the part ride in the box while it is
  carried; both tables are 2 m from where the robot starts, so every task needs
  the base or a well-placed one, and the part can only be reached from above,
  past the box's walls.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table_a
      shape: {type: box, size: [0.8, 1.0, 0.75]}
      pose: [2.3, 0.0, 0.375, 0, 0, 0]
    - name: table_b
      shape: {type: box, size: [1.2, 0.8, 0.75]}
      pose: [0.0, 2.2, 0.375, 0, 0, 0]
objects:
  - name: box
    # an open crate, 0.36 x 0.26 x 0.16 m, walls 1 cm thick, a bar handle on its
    # -x side (scripts/build_box_assembly_meshes.py)
    shape: {type: mesh, path: crate.obj}
    pose: [2.15, 0.2, 0.833, 0, 0, 0]
    grasps:
      # its side handle, from the side, fingers above and below the bar
      - {name: handle, pose: [-0.21, 0.0, 0.02, 0.5, 0.5, 0.5, 0.5]}
      - {name: handle_flipped, pose: [-0.21, 0.0, 0.02, 0.5, -0.5, 0.5, -0.5]}
  - name: lid
    shape: {type: mesh, path: lid.obj}
    rests_on: box
    pose: [2.15, 0.2, 0.92, 0, 0, 0]
    grasps:
      - {name: handle, pose: [0.0, 0.0, 0.045, 0, 3.1415927, 0]}
      - {name: handle_flipped, pose: [0.0, 0.0, 0.045, 3.1415927, 0, 0]}
  - name: part
    shape: {type: box, size: [0.12, 0.08, 0.06]}
    rests_on: box
    # standing on the crate's floor, 3 mm above it
    pose: [2.2, 0.2, 0.796, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.01, 0, 3.1415927, 0]}
      - {name: top_flipped, pose: [0.0, 0.0, 0.01, 3.1415927, 0, 0]}
  - name: small_part
    shape: {type: box, size: [0.04, 0.04, 0.04]}
    pose: [0.35, 1.95, 0.773, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.0, 0, 3.1415927, 0]}
      - {name: top_flipped, pose: [0.0, 0.0, 0.0, 3.1415927, 0, 0]}
  - name: hammer
    shape: {type: box, size: [0.26, 0.04, 0.04]}
    pose: [0.1, 1.88, 0.773, 0, 0, 0]
    grasps:
      # its handle (-x end), from above; the striking end is +x
      - {name: handle, pose: [-0.08, 0.0, 0.0, 0, 3.1415927, 0]}
      - {name: handle_flipped, pose: [-0.08, 0.0, 0.0, 3.1415927, 0, 0]}
tasks:
  - name: pick_box
    object: box
    post:
      - [2.15, 0.2, 0.933, 0, 0, 0]
  - name: place_box
    object: box
    # turned a quarter to the left: its handle towards the robot's side of the table
    post:
      - [-0.25, 2.15, 0.833, 0, 0, 1.5707963]
  - name: open_lid
    object: lid
    motion: linear
    post:
      - [-0.25, 2.15, 1.02, 0, 0, 1.5707963]
  - name: put_lid
    object: lid
    post:
      - [0.4, 2.3, 0.757, 0, 0, 1.5707963]
  - name: pick_part
    object: part
    # straight up, out of the box
    motion: linear
    post:
      - [-0.25, 2.2, 0.99, 0, 0, 1.5707963]
  - name: place_part
    object: part
    post:
      - [0.2, 1.98, 0.783, 0, 0, 1.5707963]
  - name: pick_small
    object: small_part
    post:
      - [0.35, 1.95, 0.873, 0, 0, 0]
  - name: assemble
    object: small_part
    # free to 10 cm above the part, then straight down onto it
    motion: keyframes
    keyframes:
      - [0.2, 1.98, 0.936, 0, 0, 0]
    post:
      - [0.2, 1.98, 0.836, 0, 0, 0]
  - name: pick_hammer
    object: hammer
    post:
      - [0.1, 1.88, 0.873, 0, 0, 0]
  - name: raise_hammer
    object: hammer
    # its striking end 6 cm above the small part
    post:
      - [0.11, 1.98, 0.936, 0, 0, 0]
  - name: strike
    object: hammer
    motion: linear
    post:
      - [0.11, 1.98, 0.879, 0, 0, 0]
  - name: put_hammer
    object: hammer
    post:
      - [0.1, 1.88, 0.773, 0, 0, 0]
relations:
  - {type: immediacy, from: pick_box, to: place_box}
  - {type: precedence, before: place_box, after: open_lid}
  - {type: immediacy, from: open_lid, to: put_lid}
  - {type: precedence, before: put_lid, after: pick_part}
  - {type: immediacy, from: pick_part, to: place_part}
  - {type: precedence, before: place_part, after: pick_small}
  - {type: immediacy, from: pick_small, to: assemble}
  - {type: precedence, before: assemble, after: pick_hammer}
  - {type: immediacy, from: pick_hammer, to: raise_hammer}
  - {type: immediacy, from: raise_hammer, to: strike}
  - {type: immediacy, from: strike, to: put_hammer}
