experiment: {stop: 1.0}
components: {target: {fmu: GroundTarget}}
recrod: {interval: 0.01}
