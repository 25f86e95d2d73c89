experiment: {start: 2.0, stop: 1.0}
components: {target: {fmu: GroundTarget}}
