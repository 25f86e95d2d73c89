# paper_law.yaml (the SMC law and wiring as printed) in the wind of paper_wind.yaml.
extends: [paper_law.yaml, parts/wind.yaml]
