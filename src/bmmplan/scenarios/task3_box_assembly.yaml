name: task3_box_assembly
description: >-
  The paper's Task 3 in a workshop (12 subtasks): pick a crate and place it on
  the packing bench, open its lid and put the lid aside on the assembly bench,
  take a part out of the crate and place it on the assembly bench, pick a small
  part and assemble it onto the first, then hold the part down with one arm
  while the other arm picks a hammer and seats the small part with it
  (hammering while holding: the strike is embedded in the hold), and put the
  hammer down. Either arm may take any object; the lid and the part ride in the
  crate while it is carried; the benches are 2 m from where the robot starts
  and from the table the crate stands on, past a column. No base pose is given.
  The room holds 19 obstacles (22 bodies), all but a pallet within reach of the
  work: a table with a vise, two benches against the wall with a parts bin on
  one, a tall tool cabinet between the benches, two shelving units, a cabinet,
  a wall with a tool rack and a hook rail on either side of the tool cabinet, a
  wall shelf, a pipe running through the tool cabinet's top and a junction box,
  a column, a trolley, a pallet and a floor bin. The tool cabinet stands from
  the floor to above the arms' reach, 10 cm back from the benches' front
  edges: the lid and the part go round its front from the packing bench to the
  assembly bench, and the strike lands beside it. An arm that carries an object
  there without moving the base works in the narrow space between the cabinet,
  the bench and its own body: such an assignment passes the spatial checks
  (both ends are within reach, the straight moves at each are free) and can
  fail in motion; the search then plans that window again with the base, and
  the windows before it come from the cache (seed 3: picking the part, window
  4, fails in motion once and is planned again, windows 0-3 from the cache;
  which seeds fail where moves with the planner's details: before the base's
  limits were taken in its own frame, seeds 1, 3 and 5 failed on the hammer's
  carry back to its place without the base). The part can only be reached
  from above, past the crate's walls, and lies beside the hammer and the lid
  on a crowded bench.
robot: bmm17
start:
  base: [0.0, 0.0, 0.0]
scene:
  obstacles:
    - name: table_a
      shape: {type: box, size: [0.8, 1.0, 0.75]}
      pose: [2.3, 0.0, 0.375, 0, 0, 0]
    - name: vise
      shape: {type: box, size: [0.16, 0.14, 0.16]}
      pose: [2.4, -0.25, 0.83, 0, 0, 0]
    - name: shelving
      shape: {type: box, size: [0.45, 1.4, 1.8]}
      pose: [3.05, 0.0, 0.9, 0, 0, 0]
    # two benches against the wall, the assembly bench (table_b) and the packing bench,
    # with a tall tool cabinet between them, 10 cm back from their front edges
    - name: table_b
      shape: {type: box, size: [0.72, 0.8, 0.75]}
      pose: [0.24, 2.2, 0.375, 0, 0, 0]
    - name: packing_bench
      shape: {type: box, size: [0.68, 0.8, 0.75]}
      pose: [-0.66, 2.2, 0.375, 0, 0, 0]
    - name: tool_cabinet
      shape: {type: box, size: [0.2, 0.8, 2.1]}
      pose: [-0.22, 2.3, 1.05, 0, 0, 0]
    - name: parts_bin
      shape: {type: box, size: [0.2, 0.15, 0.12]}
      pose: [-0.45, 2.5, 0.81, 0, 0, 0]
    - name: wall
      shape: {type: box, size: [4.4, 0.1, 2.4]}
      pose: [0.6, 2.75, 1.2, 0, 0, 0]
    # the tool rack and the hook rail on the wall, on either side of the tool cabinet
    - name: tool_rack
      shape: {type: box, size: [0.57, 0.03, 0.55]}
      pose: [0.165, 2.685, 1.45, 0, 0, 0]
    - name: tool_rack_left
      shape: {type: box, size: [0.13, 0.03, 0.55]}
      pose: [-0.385, 2.685, 1.45, 0, 0, 0]
    - name: hook_rail
      shape: {type: box, size: [0.52, 0.08, 0.03]}
      pose: [0.14, 2.63, 1.25, 0, 0, 0]
    - name: hook_rail_left
      shape: {type: box, size: [0.08, 0.08, 0.03]}
      pose: [-0.36, 2.63, 1.25, 0, 0, 0]
    - name: wall_shelf
      shape: {type: box, size: [1.0, 0.28, 0.03]}
      pose: [1.4, 2.56, 1.5, 0, 0, 0]
    # a pipe along the wall, through the tool cabinet's top
    - name: pipe
      shape: {type: cylinder, radius: 0.04, length: 2.92}
      pose: [1.34, 2.64, 1.95, 0, 1.5707963, 0]
    - name: pipe_left
      shape: {type: cylinder, radius: 0.04, length: 1.28}
      pose: [-0.96, 2.64, 1.95, 0, 1.5707963, 0]
    - name: junction_box
      shape: {type: box, size: [0.2, 0.1, 0.26]}
      pose: [0.6, 2.65, 1.2, 0, 0, 0]
    - name: cabinet
      shape: {type: box, size: [0.5, 0.55, 1.0]}
      pose: [1.0, 2.42, 0.5, 0, 0, 0]
    - name: column
      shape: {type: cylinder, radius: 0.15, length: 2.4}
      pose: [1.25, 1.05, 1.2, 0, 0, 0]
    - name: trolley
      shape: {type: box, size: [0.6, 0.4, 0.8]}
      pose: [2.3, -1.05, 0.4, 0, 0, 0]
    # a pallet of boxes in front of a shelving unit at the left end of the room
    - name: pallet
      shape: {type: box, size: [1.0, 0.3, 0.25]}
      pose: [-1.9, 1.1, 0.125, 0, 0, 0]
    - name: shelving_b
      shape: {type: box, size: [0.45, 1.25, 1.8]}
      pose: [-1.825, 2.125, 0.9, 0, 0, 0]
    - name: floor_bin
      shape: {type: cylinder, radius: 0.2, length: 0.5}
      pose: [1.3, -0.6, 0.25, 0, 0, 0]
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
    # a bar, 0.24 x 0.08 x 0.06 m, along the crate, standing on its floor 3 mm above it
    shape: {type: box, size: [0.24, 0.08, 0.06]}
    rests_on: box
    pose: [2.15, 0.2, 0.796, 0, 0, 0]
    grasps:
      # from above near either end, fingers across the bar
      - {name: top_minus, pose: [-0.08, 0.0, 0.01, 0, 3.1415927, 0]}
      - {name: top_minus_flipped, pose: [-0.08, 0.0, 0.01, 3.1415927, 0, 0]}
      - {name: top_plus, pose: [0.08, 0.0, 0.01, 0, 3.1415927, 0]}
      - {name: top_plus_flipped, pose: [0.08, 0.0, 0.01, 3.1415927, 0, 0]}
  - name: small_part
    shape: {type: box, size: [0.04, 0.04, 0.04]}
    pose: [0.4, 1.86, 0.773, 0, 0, 0]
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
      - [-0.55, 2.15, 0.833, 0, 0, 1.5707963]
  - name: open_lid
    object: lid
    motion: linear
    post:
      - [-0.55, 2.15, 1.02, 0, 0, 1.5707963]
  - name: put_lid
    object: lid
    post:
      - [0.42, 2.15, 0.757, 0, 0, 1.5707963]
  - name: pick_part
    object: part
    # straight up, out of the crate
    motion: linear
    post:
      - [-0.55, 2.15, 0.99, 0, 0, 1.5707963]
  - name: place_part
    object: part
    post:
      - [0.2, 2.1, 0.783, 0, 0, 1.5707963]
  - name: pick_small
    object: small_part
    post:
      - [0.4, 1.86, 0.873, 0, 0, 0]
  - name: assemble
    object: small_part
    # free to 10 cm above the part's +x end, then straight down onto it
    motion: keyframes
    keyframes:
      - [0.2, 2.16, 0.936, 0, 0, 0]
    post:
      - [0.2, 2.16, 0.836, 0, 0, 0]
  - name: hold_part
    object: part
    # take the part and hold it down where it lies while the hammer strikes
    motion: still
    post:
      - [0.2, 2.1, 0.783, 0, 0, 1.5707963]
    hold: true
  - name: pick_hammer
    object: hammer
    post:
      - [0.1, 1.88, 0.873, 0, 0, 0]
  - name: strike
    object: hammer
    # free to 8 cm above the small part (the striking end over it), then straight down
    motion: keyframes
    keyframes:
      - [0.08, 2.16, 0.959, 0, 0, 0]
    post:
      - [0.08, 2.16, 0.879, 0, 0, 0]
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
  - {type: precedence, before: assemble, after: hold_part}
  - {type: precedence, before: assemble, after: pick_hammer}
  - {type: immediacy, from: pick_hammer, to: strike}
  - {type: concurrence, container: hold_part, embedded: strike}
  - {type: immediacy, from: strike, to: put_hammer}
