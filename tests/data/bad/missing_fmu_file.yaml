experiment: {stop: 1.0}
components: {target: {fmu: ./nowhere/Target.fmu}}
