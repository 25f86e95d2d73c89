# The paper's evaluation (configs/paper_ideal.yaml: the mission of paper_scenario.yaml,
# GPS-free tracking with the target's acceleration fed forward, the SMC tuned for it) with
# realistic sensing and airframe (configs/parts/realistic.yaml: the attitude estimator on MEMS
# sensors, the altimeter, a real GPS, the camera's latency and lens, motor lag and rotor drag,
# datasheet tunings). The reference results (results/paper) come from
# this file; results/paper_ideal from the idealized one.
extends: [paper_ideal.yaml, parts/realistic.yaml]
