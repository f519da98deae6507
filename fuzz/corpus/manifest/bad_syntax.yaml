format: pickplace-recording
version: 1
frames:
  - stereo: [stereo.pcd
