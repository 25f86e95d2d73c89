# paper_manoeuvre.yaml with random turns: from the start of tracking (55 s) the walker's lateral
# acceleration is its circle's plus a Singer process (target motion 5: a first-order
# Gauss-Markov process of RMS 0.2 m/s^2 and time constant 3 s, seeded by the experiment's seed;
# docs/camera_and_target.md), at its constant 1.2 m/s.
extends: paper_manoeuvre.yaml

components:
  target:
    parameters:
      motion: 5
      singer_acc_rms: 0.2
      singer_tau: 3.0
