experiment: {stop: 1.0}
components:
  camera: {fmu: Camera}
  vision: {fmu: VisionEstimator}
connections: [{from: camera.frame, to: vision.frame, factor: 2.0}]
