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
      nameshoulder_lift_joint, r_upper_arm_roll_joint, r_elbow_fle4x_joint, -1.5700000000000001, 0, -1.5700000000000001, -1.7, ,.-5 9000001, -0.089999999999999997, 0]
