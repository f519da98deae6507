format: pickplace-recording
version: 1
frames:
  - stereo: stereo.pcd
    joints:
      names: [a, b, c]
      positions: [1, 2]
