format: pickplace-recording
version: one
seed: -1
frames: {stereo: stereo.pcd}
