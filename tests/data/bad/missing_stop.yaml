experiment: {step: 0.001}
components: {target: {fmu: GroundTarget}}
