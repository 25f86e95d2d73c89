# paper_manoeuvre.yaml with an evasive target: from the start of tracking (55 s) it jinks
# (target motion 6: a scripted zig-zag, the same whatever the UAV does; docs/camera_and_target.md):
# every 1-3 s (jink_period 2 s) a hard turn the other way at the bound (0.5 rad/s, or a_max / v
# above 2 m/s) and a new speed command between 0 and v_max = 2 m/s followed at +/- 1 m/s^2.
extends: paper_manoeuvre.yaml

components:
  target:
    parameters:
      motion: 6
      jink_period: 2.0
