experiment: {stop: 1.0, seed: 1.5}
components: {target: {fmu: GroundTarget}}
