# The wind of paper_wind.yaml as a part to put on any full config of the paper scenario:
# ``extends: [paper.yaml, parts/wind.yaml]`` (this file alone is not a system). A 3 m/s
# mean wind, light-to-moderate Dryden turbulence at the 20 m search and tracking altitude,
# and a 5 m/s 1-cosine gust along the mean wind during tracking (peak at t = 82 s). The wind
# acts on the plant through the plant's drag on the air-relative velocity (the Wind FMU's
# velocity is the Quadrotor's wind input; fmus/wind.py, docs/wind.md), 0.2 N.s/m.
# The record list replaces the base's: it is paper_scenario.yaml's and the wind's
# (tests/test_config.py checks that it keeps up with paper_scenario.yaml).
components:
  wind:
    fmu: Wind
    parameters:
      wind_speed: 3.0
      wind_direction: 0.8       # blows towards (cos 0.8, sin 0.8): roughly +x+y
      # MIL-F-8785C low altitude at h = 20 m (65.6 ft): L_w = h, L_u = L_v =
      # h / (0.177 + 0.000823 h)^1.2 (h in ft); sigmas between light and moderate
      sigma_u: 1.0
      sigma_v: 1.0
      sigma_w: 0.5
      L_u: 116.0
      L_v: 116.0
      L_w: 20.0
      V_ref: 3.0                # the frozen field passes the (slow) UAV at the mean wind speed
      gust_start: 80.0
      gust_length: 4.0
      gust_amplitude: 5.0
  uav:
    parameters:               # the rotors' drag, through which the wind acts (the Quadrotor's
      kftx: 0.2               # default; an ideal base's 5.6e-4 would let the wind act 360
      kfty: 0.2               # times more weakly): N.s/m on the air-relative velocity
      kftz: 0.2
connections:
  add:
    - wind.wx -> uav.wind_x
    - wind.wy -> uav.wind_y
    - wind.wz -> uav.wind_z
record:
  interval: 0.01
  variables:                    # paper_scenario.yaml's list and the wind
    - uav.x
    - uav.y
    - uav.z
    - uav.vx
    - uav.vy
    - uav.vz
    - uav.phi
    - uav.theta
    - uav.psi
    - uav.w*_actual
    - target.*
    - camera.u?
    - camera.n?
    - camera.visible
    - camera.frame
    - camera.x_cca
    - camera.y_cca
    - camera.r_cca
    - camera.in_cca
    - vision.*
    - guidance.*
    - controller.U?
    - controller.phi_ref
    - controller.theta_ref
    - controller.S_*
    - controller.U?_total_variation   # the chattering at the controller's step (docs/metrics.md)
    - wind.w?
