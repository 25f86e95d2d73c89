experiment: {stop: .inf}
components: {target: {fmu: GroundTarget}}
