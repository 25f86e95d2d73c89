# paper.yaml with the GPS denied from the start of tracking (t = 55 s, track_start_time):
# from then on every GPS output of the plant is garbage (gps_denied_mode 1: uniform draws of
# +/-1 km and +/-100 m/s, new every step). The tracking is as good as in paper.yaml, bit for
# bit in everything the garbage does not reach: nothing in track reads the GPS (the guidance's
# track_nav 1, fmus/parts/track_navigation.py). The GPS still feeds the recording's guidance.x..vz
# columns, which show the garbage.
extends: paper.yaml

components:
  uav:
    parameters:
      gps_denied_from: 55.0
      gps_denied_mode: 1
