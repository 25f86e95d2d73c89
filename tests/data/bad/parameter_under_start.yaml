experiment: {stop: 1.0}
components: {target: {fmu: GroundTarget, start: {speed: 1.0}}}
