# The paper's evaluation scenario (paper_scenario.yaml: GPS-free tracking, the target's
# acceleration fed forward) with realistic sensing (parts/realistic.yaml, as paper.yaml)
# and the sliding mode controller swapped for the cascaded PID of fmus/pid_controller.py:
# same interface, same connections, same plant mismatch, sensors and seeds. Compare:
# quadtrack compare results/paper results/paper_pid
extends: [paper_scenario.yaml, parts/realistic.yaml]
components:
  controller: {fmu: PidController}
