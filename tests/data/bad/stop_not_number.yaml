experiment: {stop: soon}
components: {target: {fmu: GroundTarget}}
