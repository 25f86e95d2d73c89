experiment: 5
components: {target: {fmu: GroundTarget}}
