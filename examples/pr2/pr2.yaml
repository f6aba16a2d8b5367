# Agents description of the PR2 as shipped in the PyPI package example-robot-data
# (pip install 'bmmplan[examples]'); format and walk-through: docs/robot-format.md.
name: pr2
urdf: package://example-robot-data/robots/pr2_description/urdf/pr2.urdf
base:
  joint: world_joint        # the URDF has no base joint: a planar one is added at its root
  virtual: true             # (the SRDF's virtual_joint of the same name)
  velocity_limits: [1.0, 1.0, 1.0]
left:
  joints: [l_shoulder_pan_joint, l_shoulder_lift_joint, l_upper_arm_roll_joint, l_elbow_flex_joint,
           l_forearm_roll_joint, l_wrist_flex_joint, l_wrist_roll_joint]
  ee_frame:                 # the PR2's tool frame approaches along x; the planner's grasp frames along z
    name: l_grasp_frame
    parent: l_gripper_tool_frame
    rpy: [0.0, 1.5707963267948966, 0.0]
  mount_frame: torso_lift_link
  gripper_links: [l_gripper_palm_link, l_gripper_l_finger_link, l_gripper_r_finger_link,
                  l_gripper_l_finger_tip_link, l_gripper_r_finger_tip_link]
right:
  joints: [r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint, r_elbow_flex_joint,
           r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint]
  ee_frame:
    name: r_grasp_frame
    parent: r_gripper_tool_frame
    rpy: [0.0, 1.5707963267948966, 0.0]
  mount_frame: torso_lift_link
  gripper_links: [r_gripper_palm_link, r_gripper_l_finger_link, r_gripper_r_finger_link,
                  r_gripper_l_finger_tip_link, r_gripper_r_finger_tip_link]
acceleration_limits:
  default: 4.0
  world_joint_x: 0.5
  world_joint_y: 0.5
  world_joint_yaw: 1.0
home:
  torso_lift_joint: 0.2
  # the grippers open (0.5 of the URDF's 0.548 rad): the planner models a gripper as
  # rigid, so closed fingers would sweep through every object they straddle on approach
  l_gripper_l_finger_joint: 0.5
  l_gripper_r_finger_joint: 0.5
  l_gripper_l_finger_tip_joint: 0.5
  l_gripper_r_finger_tip_joint: 0.5
  r_gripper_l_finger_joint: 0.5
  r_gripper_r_finger_joint: 0.5
  r_gripper_l_finger_tip_joint: 0.5
  r_gripper_r_finger_tip_joint: 0.5
  l_shoulder_pan_joint: 0.6
  l_shoulder_lift_joint: 0.3
  l_upper_arm_roll_joint: 1.5
  l_elbow_flex_joint: -1.6
  l_wrist_flex_joint: -1.0
  r_shoulder_pan_joint: -0.6
  r_shoulder_lift_joint: 0.3
  r_upper_arm_roll_joint: -1.5
  r_elbow_flex_joint: -1.6
  r_wrist_flex_joint: -1.0
disabled_collisions: package://example-robot-data/robots/pr2_description/srdf/pr2.srdf
