experiment: {stop: 1.0}
components: {target: {fmu: fmu_truncated.fmu}}
