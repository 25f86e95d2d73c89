experiment: {stop: 1.0}
components: {target: {fmu: GroundTarget, parameter: {speed: 1.0}}}
