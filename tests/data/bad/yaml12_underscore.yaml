experiment: {stop: 1.0}
components:
  target: {fmu: GroundTarget, parameters: {speed: 1_000}}
