# The paper's evaluation scenario (paper.yaml, the default controller) in wind
# (configs/parts/wind.yaml: 3 m/s mean wind, Dryden turbulence, a 5 m/s gust at 80-84 s).
# The controller is not retuned for it.
extends: [paper.yaml, parts/wind.yaml]
