experiment: {stop: 1.0, algorithm: gauss-seidle}
components: {target: {fmu: GroundTarget}}
