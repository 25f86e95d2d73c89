# stop: .inf is an endless run (until Ctrl-C, docs/config.md); minus infinity is no stop time
experiment: {stop: -.inf}
components: {target: {fmu: GroundTarget}}
