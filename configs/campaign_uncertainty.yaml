# Robustness of search and track under +/-15 % plant uncertainty and random target motions
# `quadtrack sweep configs/campaign_uncertainty.yaml --workers 2`; docs/campaigns.md.
#
# Base: the search-and-track mission (detection-triggered tracking, noise on), 100 s (the
# target is found after ~23 s in the base run; 100 s leaves > 35 s of settled tracking).
#
# Plant: every plant constant of the uav is drawn uniformly within +/-15 % of the NOMINAL
# value, i.e. of the controller's model (the `set` below puts m, Ixx, Iyy, Izz back from the
# base config's +15 % to nominal first; draws are around the value after `set`). This is the
# paper's +/-15 % plant/controller mismatch, on both sides, on every constant at once.
#
# Target: a circle (motion 2) or stop-and-go on a circle (motion 3: 6 s at the speed, 3 s at
# rest, turning while it moves), with random start heading, speed and turn rate. Not motion 4
# (random manoeuvres): a random walk at up to 1 m/s drifts out of the search footprint
# (> 19 m from the search centre) within 20-30 s in a third of the runs (checked with the
# target model alone), so the search could not find it in its first lap. Its start is drawn within +/-1.5 m of the base config's start (which lies
# where the circular search at 20 m finds it in its first lap); circles have radii 1.25-4 m
# (speed 0.5-1.0 m/s, turn rate 0.25-0.4 rad/s, left turns), so that the target stays near
# the place where the search finds it.
base: search_and_track.yaml
runs: 200
seed: 20260915
seeds: random            # experiment.seed drawn per run: sensor noise, pixel noise, target manoeuvres
set:
  experiment.stop: 100.0
  mission.figures: false # no per-run figures (the campaign draws its own)
  uav.m: 0.65            # nominal: the draws below are +/-15 % around the controller's model
  uav.Ixx: 0.0075
  uav.Iyy: 0.0075
  uav.Izz: 0.013
  target.v_max: 1.0      # a walking person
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
  target.motion: {dist: choice, values: [2, 3]}
  target.xt0: {dist: uniform, plus_minus: 1.5}
  target.yt0: {dist: uniform, plus_minus: 1.5}
  target.psit0: {dist: uniform, low: -3.14159, high: 3.14159}
  target.speed: {dist: uniform, low: 0.5, high: 1.0}
  target.turn_rate: {dist: uniform, low: 0.25, high: 0.4}
success:                 # the default criterion, written out
  horizontal_error_rms_settled: {max: 0.15}
  in_view_share_settled: {min: 0.99}
