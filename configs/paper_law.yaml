# paper.yaml with the law and the wiring as printed (the reference of the GPS-free tracking): the SMC
# without the target's acceleration (x_d'' = 0, eq 22-25: it is left to the disturbance bound
# D), the guidance on the vision errors as they come (guidance.track_nav 0) and the GPS
# velocity in the vertical rate of track (track_dez_source 1) and in the drag terms, in every
# phase. Its results are those of paper.yaml before the GPS-free tracking, to the bit (the
# recording has the new variables besides).
extends: paper_scenario.yaml

components:
  guidance:
    parameters:
      track_nav: 0
  controller:
    open: [ddx_d, ddy_d, ddz_d]   # the target's acceleration: the printed law has none

connections:
  remove:
    - "guidance.dd?_d -> controller.*"
    - "guidance.nav_v? -> controller.*"
  add:
    - uav.gps_vx -> controller.vx
    - uav.gps_vy -> controller.vy
    - uav.gps_vz -> controller.vz
