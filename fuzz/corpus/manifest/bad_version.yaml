format: pickplace-recording
version: 2
frames:
  - stereo: stereo.pcd
