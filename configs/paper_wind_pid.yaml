# paper_pid.yaml (the cascaded PID in the GPS-free scenario) in the wind of paper_wind.yaml.
extends: [paper_pid.yaml, parts/wind.yaml]
