# The paper's evaluation (configs/paper_scenario.yaml: the mission, GPS-free tracking with
# the target's acceleration fed forward) with the SMC tuned for the feedforward, on the
# idealized sensors and airframe of the paper's world: the true attitude plus white noise,
# an altimeter and an accelerometer of white noise, a GPS at 1 kHz with 2 cm of white noise,
# a camera without latency or distortion, ideal motors and the OS4's drag. This was
# paper.yaml before the realistic suite; its results (results/paper_ideal) are what paper.yaml's were,
# to the bit. configs/paper.yaml is this file with realistic sensing
# (configs/parts/realistic.yaml).
extends: paper_scenario.yaml

components:
  guidance:
    parameters:
      # soft start of the horizontal clip at 2 m/s (1 by default): with the lag gone the lock
      # from 20 m is what is left to shorten (4.75 s to lock at 1 m/s, 4.3 s at 2 m/s, before
      # the retuning below)
      e_h_ramp: 2.0
  controller:
    parameters:
      # steeper horizontal surfaces (1 by default): with the target's acceleration fed forward
      # the reaching law no longer carries it, and the approach is faster (chattering stays
      # below the printed law's 4.28)
      lambda_x: 1.5
      lambda_y: 1.5
      # an integral sliding surface S = e' + lambda e + lambda_i int(e) (0 by default: eq 13 as
      # printed) for what the feedforward does not know: the filter's residual, the wind
      # (paper_wind.yaml: 0.24 m RMS, 0.69 m max without it, 0.08 / 0.37 with it)
      lambda_i_x: 1.0
      lambda_i_y: 1.0
