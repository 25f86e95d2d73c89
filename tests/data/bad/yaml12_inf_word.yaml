experiment: {stop: inf}
components:
  target: {fmu: GroundTarget}
  camera: {fmu: Camera}
