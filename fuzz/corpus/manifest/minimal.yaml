{format: pickplace-recording, version: 1, frames: [{stereo: s.pcd}]}
