experiment: {stop: 1.0}
components: {target: {fmu: 3}}
