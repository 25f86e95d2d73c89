# The realistic suite under Monte Carlo: 200 runs of the paper's evaluation with realistic
# sensing (configs/paper_manoeuvre.yaml: paper.yaml's sensors, estimators and airframe, the
# IMM tracker), each run with its own sensor errors, target motion and plant.
# `quadtrack sweep configs/campaign_sensors.yaml --in-process --out results/campaign_sensors`;
# docs/campaigns.md.
#
# Sensor errors: experiment.seed drawn per run: every seeded error of the Quadrotor's sensors
# (the gyroscope's and accelerometer's turn-on bias, bias instability, random walk, scale
# factor and misalignment, the magnetometer's noise and hard iron, the barometer's drift, the
# rangefinder's noise; docs/sensors.md), the GPS drift, the pixel noise and the target's
# manoeuvres.
#
# Target: from the forced start of tracking at 55 s (until then paper.yaml's walker, in view
# when tracking starts) a circle (motion 2), stop-and-go (3) or Singer turns (5), as in
# paper_manoeuvre*.yaml. Not the evasive jinks (6): its settled error on the idealized
# sensors alone is 0.086 m RMS, above the campaign's 95th-percentile bound of 0.06 m
# (results/README.md, "Manoeuvring targets").
#
# Plant: every constant of the uav drawn uniformly within +/-15 % of the controller's nominal
# model (the set below puts m, Ixx, Iyy, Izz back from the base's +15 % first; draws are
# around the value after set), and the motor lag within +/-15 % of its 30 ms.
base: paper_manoeuvre.yaml
runs: 200
seed: 20261218
seeds: random
set:
  mission.figures: false
  uav.m: 0.65
  uav.Ixx: 0.0075
  uav.Iyy: 0.0075
  uav.Izz: 0.013
vary:
  uav.m: {dist: uniform, relative: 0.15}
  uav.l: {dist: uniform, relative: 0.15}
  uav.Ixx: {dist: uniform, relative: 0.15}
  uav.Iyy: {dist: uniform, relative: 0.15}
  uav.Izz: {dist: uniform, relative: 0.15}
  uav.Jr: {dist: uniform, relative: 0.15}
  uav.b: {dist: uniform, relative: 0.15}
  uav.d: {dist: uniform, relative: 0.15}
  uav.kfax: {dist: uniform, relative: 0.15}
  uav.kfay: {dist: uniform, relative: 0.15}
  uav.kfaz: {dist: uniform, relative: 0.15}
  uav.kftx: {dist: uniform, relative: 0.15}
  uav.kfty: {dist: uniform, relative: 0.15}
  uav.kftz: {dist: uniform, relative: 0.15}
  uav.motor_tau: {dist: uniform, relative: 0.15}
  target.motion: {dist: choice, values: [2, 3, 5]}
success:
  horizontal_error_rms_settled: {max: 0.15}
  in_view_share_settled: {min: 0.99}
