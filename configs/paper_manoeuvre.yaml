# The paper's evaluation (paper.yaml) with a target that manoeuvres: stop-and-go (motion 3),
# and the GPS-free tracking's manoeuvre-adaptive tracker. The Singer turns and the evasive jinks
# are paper_manoeuvre_singer.yaml and paper_manoeuvre_evasive.yaml (this file with the target's
# motion swapped). What they must meet: at most 0.10 m RMS true horizontal error over
# the whole tracking window after lock (lost time included), no loss longer than 1 s
# (metrics.json: horizontal_error_rms_after_lock, longest_loss; docs/metrics.md).
#
# Target: paper.yaml's walker on its circle (1.2 m/s, 0.2 rad/s) until the forced start of
# tracking at 55 s (target.t_manoeuvre), so that it is in view when tracking starts as in the
# paper's evaluation; from then on it stops and goes: 6 s commanded at 1.2 m/s (turning at
# 0.2 rad/s while it moves), 3 s at rest, the speed changing at +/- 1 m/s^2 (a_max): its
# acceleration jumps by 1 m/s^2 four times in every 9 s cycle.
extends: paper.yaml

components:
  target:
    parameters:
      motion: 3
      t_manoeuvre: 55.0
      t_go: 6.0
      t_stop: 3.0
  guidance:
    parameters:
      # The interacting multiple model (IMM) of a quiet and a manoeuvre model instead of the
      # one Kalman filter of the target's acceleration (docs/guidance.md; its parameters the
      # MissionGuidance's defaults, tuned in closed loop: results/README.md). The one filter
      # (kf_jerk_psd 0.05, tuned for a steady turn) follows each jump of the acceleration
      # with a lag, twice the IMM's error on these targets.
      kf_target_model: 1
      # The soft start of the horizontal clip at the MissionGuidance's default 1 m/s (paper.yaml
      # 2 m/s, for a fast lock on its circle): the approach from 20 m winds the integral
      # sliding surface up less, and the overshoot after the lock is smaller (evasive: 0.29 m
      # at most after lock instead of 0.35, 0.089 m RMS instead of 0.096; lock 3.6 s, not 2.9).
      e_h_ramp: 1.0
      # e' and a_t low-passed (first order) before the controller: the IMM's estimates jump
      # at every frame, and its quick gains made the torques chatter (on the idealized sensors
      # 40 ms, about a frame: chattering index from the 10 ms recording 5.1 against 10.8
      # unfiltered, 0.071 m RMS after lock instead of 0.070). On the realistic sensing 80 ms:
      # its estimates are noisier, and the longer low-pass follows the target more closely
      # (0.080 m RMS after lock with the integral below, 0.087 with 40 ms).
      kf_output_tau: 0.08
  controller:
    parameters:
      # half paper.yaml's integral slope of the horizontal surfaces (1): the integral wound up
      # during the approach from 20 m is the overshoot after the lock, larger on the realistic
      # sensing (0.100 m RMS after lock with 1, 0.087 with 0.5)
      lambda_i_x: 0.5
      lambda_i_y: 0.5
