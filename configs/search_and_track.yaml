# The full strategy of Fig. 1 with detection-triggered tracking (track_mode 0).
#
# Everything is as in paper.yaml (plant +15 %, noise on, saturation function) except that
# tracking starts only when the camera detects the target: the target's centre in the camera
# coverage area with all four vertices in the image for 1 s. (With the 0.2 s default, on the
# realistic suite, tracking began with the target near the edge of the view at 20 m: the tilt
# that accelerates the UAV toward it swung the body-fixed camera away, and track and lost
# alternated 11 times in 12 s before the lock, 15.2 s after the start of tracking. Held 1 s,
# the target is inside the view when tracking begins: no loss, lock 3.1 s later; the first
# sightings, from 22 s, are shorter than 1 s, and tracking begins at 40.8 s.) The target is unknown to the
# guidance: it walks (0.8 m/s) on a small circle of 3 m radius whose centre lies 14 m from
# the search start point (8, 7), beyond the footprint of the climb and away from the cross
# path, so that only the circular search at 20 m can find it, about half a lap in.
extends: paper.yaml

experiment:
  stop: 120.0

components:
  target:
    parameters:
      motion: 2
      xt0: 4.0
      yt0: 19.12
      psit0: 1.5708
      speed: 0.8
      turn_rate: 0.26667
  guidance:
    parameters:
      track_mode: 0      # on detection only
      confirm_time: 1.0  # [s] the detection held this long (see above)
