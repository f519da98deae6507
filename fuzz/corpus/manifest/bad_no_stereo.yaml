format: pickplace-recording
version: 1
frames:
  - laser: laser.pcd
    stamp: 1
