# The paper's evaluation scenario (paper_scenario.yaml: GPS-free tracking, the target's
# acceleration fed forward) with the sliding mode controller swapped for the
# cascaded PID of fmus/pid_controller.py: same interface, same connections, same plant
# mismatch, noise and seeds. Compare: quadtrack compare results/paper results/paper_pid
extends: paper_scenario.yaml
components:
  controller: {fmu: PidController}
