format: pickplace-recording
version: 1
generator: pickplace
seed: 18446744073709551615
frames:
  - stamp: 0.5
    stereo: stereo_000.pcd
    laser: laser_000.pcd
    joints: {names: [torso_lift_joint, head_pan_joint], positions: [0.02, -0.2]}
  - stamp: 1.5
    stereo: stereo_001.pcd
