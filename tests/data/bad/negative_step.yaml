experiment: {stop: 1.0, step: -0.001}
components: {target: {fmu: GroundTarget}}
