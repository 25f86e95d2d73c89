# The paper's evaluation scenario (ICINCO 2022, section 6): the mission, the sensors and the
# wiring, with the components' default tuning. configs/paper.yaml is this with the tuning of
# the feedforward SMC; paper_law.yaml with the law and the wiring as printed; paper_pid.yaml
# with a cascaded PID instead of the SMC.
#
# The UAV starts level at (0, 0, 0.1) m, crosses at 5 m to the search start point (8, 7),
# climbs to 20 m and searches on the circle of radius R_cca around it; tracking is forced at
# t = 55 s (track_mode 1) with the target in view, as in the paper's evaluation. Sensor and
# pixel noise are on, and the controller uses the saturation function sat(S/Phi).
#
# Parameter mismatch: the PLANT is 15 % heavier and 15 % more inert than the controller's
# nominal model (m, Ixx, Iyy, Izz +15 %), i.e. the controller underestimates the plant; this
# is the harder side of the paper's +/-15 % for hover thrust.
#
# Target: a person walking at 1.2 m/s who keeps turning (motion 2: a circle of 6 m radius,
# turn rate 0.2 rad/s, round the search start point). It is fair: walking pace, a turn that
# never stops (so the target's acceleration, unknown to the UAV, is never zero), and the UAV
# knows neither its path nor its speed. Its phase puts it in view when tracking starts at
# 55 s, as in the paper's evaluation ("the target is always visible").
#
# Tracking without GPS (section 2.2: in the tracking phase the UAV relies on vision, the IMU
# and the altimeter): guidance.track_nav 1. In track the guidance reads no GPS input: Kalman
# filters on the visual errors with the accelerometer as known input (relative position,
# velocity and the target's acceleration per axis) and on the altimeter (altitude and its
# rate); the estimated target acceleration is fed forward as the x_d'' of eq (22), which the
# paper takes as 0 (docs/control.md). configs/paper_gps_denied.yaml denies the GPS from 55 s.
experiment:
  start: 0.0
  stop: 120.0
  step: 0.001
  seed: 7
  algorithm: gauss-seidel

# The physical facts that several components carry, each stated once for the system and
# bound to every component's own parameter (docs/config.md, "System parameters"). Without a
# value each takes the models' common default (estimators/geometry.py: a 0.2 m half side, the
# camera 5 cm below the centre of mass); set one here, in a config that extends this one
# (parameters: {target_half_side: 0.25}) or with --set parameters.target_half_side=0.25.
parameters:
  target_half_side:
    description: half side of the square target (vertices +/-s, +/-s, 0)
    bind: [target.half_size, camera.half_size, vision.half_size]
  camera_mount_z:
    description: the camera's z in the body frame (z up; below the centre of mass < 0)
    # the estimator's cam_offset is the camera's distance below the centre of mass: -cam_z
    bind: [camera.cam_z, {to: vision.cam_offset, factor: -1.0}, guidance.cam_z]
  # The camera's pinhole intrinsics (eq 33) as the estimating side knows them: the vision
  # estimator's and the guidance's (its footprint, fmus/parts/coverage.py); here the Camera's
  # own, configs/parts/realistic.yaml binds its calibrated cal_* instead.
  camera_f:
    description: focal length
    bind: [camera.f, vision.f, guidance.f]
  camera_kx:
    description: pixels per metre along u (x_cam)
    bind: [camera.kx, vision.kx, guidance.kx]
  camera_ky:
    description: pixels per metre along n (y_cam)
    bind: [camera.ky, vision.ky, guidance.ky]
  camera_u0:
    description: principal point u
    bind: [camera.u0, vision.u0, guidance.u0]
  camera_n0:
    description: principal point n
    bind: [camera.n0, vision.n0, guidance.n0]
  camera_width:
    description: image width [px]
    bind: [camera.width, vision.width, guidance.width]
  camera_height:
    description: image height [px]
    bind: [camera.height, vision.height, guidance.height]

components:
  uav:
    fmu: Quadrotor
    # the disturbance inputs and the air's velocity (parts/wind.yaml connects it) stay open
    open: [fdx, fdy, fdz, tdx, tdy, tdz, wind_x, wind_y, wind_z]
    parameters:
      m: 0.7475          # 0.65 kg + 15 %
      Ixx: 0.008625      # +15 %
      Iyy: 0.008625      # +15 %
      Izz: 0.01495       # +15 %
      z0: 0.1
      # the idealized airframe of the paper's model: ideal motors and the OS4's drag
      # (configs/parts/realistic.yaml: the Quadrotor's defaults, 30 ms and 0.2 N.s/m)
      motor_tau: 0.0
      kftx: 5.567e-4
      kfty: 5.567e-4
      kftz: 6.354e-4
      gps_pos_noise: 0.02
      gps_vel_noise: 0.02
      imu_att_noise: 0.001
      imu_rate_noise: 0.005
      alt_noise: 0.02
      imu_acc_noise: 0.05  # m/s2, a MEMS accelerometer's noise at 1 kHz
  target:
    fmu: GroundTarget
    parameters:
      motion: 2
      xt0: 13.86
      yt0: 8.29
      psit0: 1.787
      speed: 1.2
      turn_rate: 0.2
  camera:
    fmu: Camera
    open: [alt_prior, phi_prior, theta_prior]   # the detector's priors: prior_source 1 only
    parameters:
      pixel_noise: 0.5
      latency: 0.0      # [s] the image's outputs at once (configs/parts/realistic.yaml: 50 ms)
  vision:
    fmu: VisionEstimator
    parameters:
      flow_method: 1     # Kalman-smoothed optic flow
      # eq (39) with the camera height from the altimeter, as the paper's Remark 1 says
      # (the eq 49 height of a 10 px target at 20 m is uncertain by ~5 %, and eq 39 with it)
      depth_source: 1
  guidance:
    fmu: MissionGuidance
    parameters:
      track_mode: 1      # forced at track_start_time (the paper's evaluation setting)
      track_start_time: 55.0
      # The vertical rate in track from the altimeter/GPS (-vz, exact for a ground target):
      # the paper combines the visual measurements with the IMU and the altimeter in this
      # phase (section 2.2). The optic-flow dez of a 40 px target is noisy and, fed to the z
      # loop, drove a 1 Hz vertical oscillation of +/-7 cm (guidance.track_dez_source: 0).
      track_dez_source: 1
      # GPS-free tracking (fmus/parts/track_navigation.py; docs/guidance.md): in track the errors,
      # their rates and the target's acceleration come from Kalman filters on vision, IMU
      # and altimeter (dez = -vz from the altitude filter instead of the GPS of
      # track_dez_source 1), the feedforward ddx_d ddy_d from the target's estimate.
      track_nav: 1
      # the no-descent rule's footprint and the search circle from the Camera's r_cca and
      # r_cca_level (its true pose; configs/parts/realistic.yaml: from the estimated attitude
      # and the altimeter, footprint_source 1)
      footprint_source: 0
  controller:
    fmu: SlidingModeController
    parameters:        # the nominal drag: the plant's above
      kftx: 5.567e-4
      kfty: 5.567e-4
      kftz: 6.354e-4

connections:
  # the camera sees the true poses
  - uav.x -> camera.x
  - uav.y -> camera.y
  - uav.z -> camera.z
  - uav.phi -> camera.phi
  - uav.theta -> camera.theta
  - uav.psi -> camera.psi
  - target.xt -> camera.xt
  - target.yt -> camera.yt
  - target.zt -> camera.zt
  - target.psit -> camera.psit
  # the estimator: image features and the IMU
  - camera.u1 -> vision.u1
  - camera.u2 -> vision.u2
  - camera.u3 -> vision.u3
  - camera.u4 -> vision.u4
  - camera.n1 -> vision.n1
  - camera.n2 -> vision.n2
  - camera.n3 -> vision.n3
  - camera.n4 -> vision.n4
  - camera.visible -> vision.visible
  - camera.frame -> vision.frame
  - camera.exposure_time -> vision.exposure_time   # the attitude of the image's exposure
  - uav.imu_phi -> vision.phi
  - uav.imu_theta -> vision.theta
  - uav.imu_psi -> vision.psi
  - uav.imu_psi_dot -> vision.psi_dot
  - uav.alt -> vision.alt
  # the guidance: GPS, camera detection, vision errors
  - uav.gps_x -> guidance.x
  - uav.gps_y -> guidance.y
  - uav.gps_z -> guidance.z
  - uav.gps_vx -> guidance.vx
  - uav.gps_vy -> guidance.vy
  - uav.gps_vz -> guidance.vz
  - camera.visible -> guidance.visible
  - camera.in_cca -> guidance.in_cca
  - camera.r_cca -> guidance.r_cca
  - camera.r_cca_level -> guidance.r_cca_level   # the search circle: hover coverage
  - vision.ex -> guidance.vis_ex
  - vision.ey -> guidance.vis_ey
  - vision.ez -> guidance.vis_ez
  - vision.dex -> guidance.vis_dex
  - vision.dey -> guidance.vis_dey
  - vision.dez -> guidance.vis_dez
  - vision.valid -> guidance.vis_valid
  # ... and for the GPS-free tracking: the estimate's frame, IMU attitude, accelerometer,
  # altimeter
  - vision.estimate_frame -> guidance.vis_frame
  - vision.estimate_time -> guidance.vis_time      # a delayed measurement (the latency)
  - uav.imu_phi -> guidance.phi
  - uav.imu_theta -> guidance.theta
  - uav.imu_psi -> guidance.psi
  - uav.imu_ax -> guidance.acc_x
  - uav.imu_ay -> guidance.acc_y
  - uav.imu_az -> guidance.acc_z
  - uav.alt -> guidance.alt
  # the controller: errors and the desired acceleration x_d'' (eq 22) from the guidance, IMU
  # attitude and rates, and for the drag term the guidance's navigation velocity (GPS out of
  # track; in track the altitude filter's and the accelerometer's dead reckoning)
  - guidance.ddx_d -> controller.ddx_d
  - guidance.ddy_d -> controller.ddy_d
  - guidance.ddz_d -> controller.ddz_d
  - guidance.ex -> controller.ex
  - guidance.ey -> controller.ey
  - guidance.ez -> controller.ez
  - guidance.dex -> controller.dex
  - guidance.dey -> controller.dey
  - guidance.dez -> controller.dez
  - guidance.psi_d -> controller.psi_d
  - uav.imu_phi -> controller.phi
  - uav.imu_theta -> controller.theta
  - uav.imu_psi -> controller.psi
  - uav.imu_p -> controller.p
  - uav.imu_q -> controller.q
  - uav.imu_r -> controller.r
  - guidance.nav_vx -> controller.vx
  - guidance.nav_vy -> controller.vy
  - guidance.nav_vz -> controller.vz
  # the rotors
  - controller.w1 -> uav.w1
  - controller.w2 -> uav.w2
  - controller.w3 -> uav.w3
  - controller.w4 -> uav.w4

record:
  interval: 0.01
  variables:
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

mission:          # after the run: metrics.json and the paper's figures in the output folder
  figures: true
