# Agents description of the built-in robot bmm17 (format: docs/robot-format.md).
name: bmm17
urdf: bmm17.urdf
base:
  type: holonomic
  joints: [base_x, base_y, base_yaw]
left:
  joints: [left_joint_1, left_joint_2, left_joint_3, left_joint_4, left_joint_5, left_joint_6, left_joint_7]
  ee_frame: left_ee
  mount_frame: left_link_0
  gripper_links: [left_link_7, left_gripper]
right:
  joints: [right_joint_1, right_joint_2, right_joint_3, right_joint_4, right_joint_5, right_joint_6, right_joint_7]
  ee_frame: right_ee
  mount_frame: right_link_0
  gripper_links: [right_link_7, right_gripper]
# Acceleration limits are not part of URDF. Arm joints: 4 rad/s^2 (a cautious
# default; the manufacturer publishes no figure). Base: 0.5 m/s^2 and 1 rad/s^2.
acceleration_limits:
  default: 4.0
  base_x: 0.5
  base_y: 0.5
  base_yaw: 1.0
# Home: both arms lowered in front of the torso, grippers ahead (0.66, +-0.27, 0.80) m.
home:
  left_joint_1: 0.7
  left_joint_2: 1.5
  left_joint_3: -0.25
  left_joint_4: -1.7
  left_joint_5: 0.7
  left_joint_6: -1.7
  left_joint_7: 0.0
  right_joint_1: -0.7
  right_joint_2: 1.5
  right_joint_3: 0.25
  right_joint_4: -1.7
  right_joint_5: -0.7
  right_joint_6: -1.7
  right_joint_7: 0.0
disabled_collisions: bmm17_disabled_collisions.yaml
