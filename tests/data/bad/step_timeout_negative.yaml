experiment: {stop: 1.0, step_timeout: -1}
components: {target: {fmu: GroundTarget}}
