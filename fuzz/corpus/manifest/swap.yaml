format: pickplace-recording
version: 1
generator: pickplace
scene: scene.yaml
seed: 1
frames:
  - stamp: 1
    stereo: stereo.pcd
    laser: laser.pcd
    joints:
      names: [torso_lift_joint, head_pan_joint, head_tilt_joint, r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint, r_elbow_flex_joint, r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint, l_shoulder_pan_joint, l_shoulder_lift_joint, l_upper_arm_roll_joint, l_elbow_flex_joint, l_forearm_roll_joint, l_wrist_flex_joint, l_wrist_roll_joint, r_gripper_joint]
      positions: [0.02, -0.20000000000000001, 0.59999999999999998, -1.5700000000000001, 0, -1.5700000000000001, -1.7, 0, -0.59999999999999998, 0, 0.059999999999999998, 1.25, 1.79, -1.6799999999999999, -1.73, -0.10000000000000001, -0.089999999999999997, 0]
