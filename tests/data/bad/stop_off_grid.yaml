experiment: {stop: 1.0005, step: 0.001}
components: {target: {fmu: GroundTarget}}
