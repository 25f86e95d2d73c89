# Realistic sensing and airframe, as a part to put on a full config of the paper scenario:
# ``extends: [paper_ideal.yaml, parts/realistic.yaml]`` (this file alone is not a system).
# What it changes (docs/sensors.md):
#
# * attitude, rates, yaw rate: the AttitudeEstimator (a complementary filter on SO(3) with
#   gyro-bias integral, GPS-velocity aided; the wiring of parts/ahrs.yaml, repeated here)
#   from the plant's MEMS gyroscope and accelerometer (Bosch BMI088 class) and magnetometer,
#   at the controller, the guidance and the vision estimator, in every phase;
# * height above the ground: the Altimeter (the rangefinder levelled with the estimated
#   attitude, the barometer beyond its 12 m with its offset learned), at the vision
#   estimator, the guidance's altitude filter and the height the guidance holds in cross and
#   search (its z: a multirotor holds its altitude on its altimeter, not on the GPS);
# * the guidance's accelerometer: the MEMS one (acc_*);
# * GPS: a u-blox NEO-M8N class receiver, 5 Hz, velocity 0.05 m/s, a position error of
#   metres correlated over minutes (1.5 m per horizontal axis, 3 m vertical, 100 s);
# * camera: 50 ms from exposure to features, a real lens (4.4 % barrel at the corners) and
#   the estimating side's calibration of it (0.5 % focal length, 1.5 / -1 px principal point,
#   k1 k2 off by 0.01; docs/rendering.md "Lens distortion"): the vision estimator and the
#   guidance take the calibrated intrinsics through the system parameters; the Camera's
#   coverage geometry (its true pose) reaches nothing: the guidance's footprint is its own,
#   from the estimated attitude and the altimeter, and a detection is the target's four
#   vertices in the image (not the coverage circle's truth);
# * airframe: 30 ms motor lag, 0.2 N.s/m of rotor drag on the air-relative velocity (the
#   Quadrotor's defaults; the controller's nominal drag the same);
# * the filters' tunings from the datasheets, not the simulation's exact sigmas: the
#   guidance's accelerometer noise 0.07 m/s2 per 1 ms sample (the BMI088's 190 ug/sqrt(Hz)
#   at 1 kHz, 0.059, with the attitude estimate's 2 mrad of noise times g), the altimeter's
#   0.05 m (the TFmini Plus's +/-5 cm).
#
# The record list replaces the base's: paper_scenario.yaml's, the estimators' and the true
# rates (tests/test_config.py checks that it keeps up with paper_scenario.yaml).
parameters:
  # the estimating side's intrinsics: the calibration's (the Camera's f, u0, n0 are the true
  # lens's, its defaults 0.004 m, 320 px, 240 px)
  camera_f:
    value: 0.00402
    bind: [camera.cal_f, vision.f, guidance.f]
  camera_kx:
    bind: [camera.kx, camera.cal_kx, vision.kx, guidance.kx]
  camera_ky:
    bind: [camera.ky, camera.cal_ky, vision.ky, guidance.ky]
  camera_u0:
    value: 321.5
    bind: [camera.cal_u0, vision.u0, guidance.u0]
  camera_n0:
    value: 239.0
    bind: [camera.cal_n0, vision.n0, guidance.n0]
components:
  ahrs:
    fmu: AttitudeEstimator
  altimeter:
    fmu: Altimeter
    multiple: 10              # 100 Hz: the rangefinder's rate
  uav:
    parameters:
      motor_tau: 0.03         # [s] (the Quadrotor's default)
      kftx: 0.2               # [N.s/m] rotor drag on the air-relative velocity (its default)
      kfty: 0.2
      kftz: 0.2
      gps_rate: 5.0           # [Hz] NEO-M8N: 5 Hz navigation rate
      gps_pos_noise: 0.3      # [m] per sample, white
      gps_drift: 1.5          # [m] per horizontal axis, Gauss-Markov (CEP 1.8 m)
      gps_drift_z: 3.0        # [m]
      gps_drift_time: 100.0   # [s]
      gps_vel_noise: 0.05     # [m/s] per sample (the datasheet's velocity accuracy)
  controller:
    parameters:               # the nominal drag: the plant's
      kftx: 0.2
      kfty: 0.2
      kftz: 0.2
  camera:
    parameters:
      latency: 0.05           # [s] exposure, readout and detection
      k1: -0.12               # the true lens: a 1/4-inch sensor behind a 65 deg lens
      k2: 0.08
      p1: 0.0004
      p2: -0.0003
      calibrated: 1           # the calibration's optics for the pixels it outputs
      cal_k1: -0.11
      cal_k2: 0.07
  guidance:
    parameters:
      footprint_source: 1     # its footprint from the estimated attitude and the altimeter
      detect_require_cca: false
      kf_acc_noise: 0.07      # [m/s2] per 1 ms sample: the datasheet's density at 1 kHz
      kf_alt_noise: 0.05      # [m] the rangefinder's datasheet accuracy
connections:
  remove:
    - "uav.imu_* -> *"
    - "uav.alt -> *"
    - uav.gps_z -> guidance.z
    - camera.r_cca -> guidance.r_cca
    - camera.r_cca_level -> guidance.r_cca_level
    - camera.in_cca -> guidance.in_cca
  add:
    # the AttitudeEstimator (parts/ahrs.yaml)
    - uav.gyro_x -> ahrs.gyro_x
    - uav.gyro_y -> ahrs.gyro_y
    - uav.gyro_z -> ahrs.gyro_z
    - uav.acc_x -> ahrs.acc_x
    - uav.acc_y -> ahrs.acc_y
    - uav.acc_z -> ahrs.acc_z
    - uav.mag_x -> ahrs.mag_x
    - uav.mag_y -> ahrs.mag_y
    - uav.mag_z -> ahrs.mag_z
    - uav.gps_vx -> ahrs.gps_vx
    - uav.gps_vy -> ahrs.gps_vy
    - uav.gps_vz -> ahrs.gps_vz
    - ahrs.phi -> controller.phi
    - ahrs.theta -> controller.theta
    - ahrs.psi -> controller.psi
    - ahrs.p -> controller.p
    - ahrs.q -> controller.q
    - ahrs.r -> controller.r
    - ahrs.phi -> vision.phi
    - ahrs.theta -> vision.theta
    - ahrs.psi -> vision.psi
    - ahrs.psi_dot -> vision.psi_dot
    - ahrs.phi -> guidance.phi
    - ahrs.theta -> guidance.theta
    - ahrs.psi -> guidance.psi
    # the Altimeter
    - uav.range -> altimeter.range
    - uav.range_valid -> altimeter.range_valid
    - uav.baro_alt -> altimeter.baro_alt
    - ahrs.phi -> altimeter.phi
    - ahrs.theta -> altimeter.theta
    - altimeter.alt -> vision.alt
    - altimeter.alt -> guidance.alt
    - altimeter.alt -> guidance.z
    # the guidance's accelerometer: the MEMS one
    - uav.acc_x -> guidance.acc_x
    - uav.acc_y -> guidance.acc_y
    - uav.acc_z -> guidance.acc_z
    # the detector's priors (render 1: configs/paper_rendered.yaml), from what the UAV knows
    - altimeter.alt -> camera.alt_prior
    - ahrs.phi -> camera.phi_prior
    - ahrs.theta -> camera.theta_prior
record:
  interval: 0.01
  variables:                    # paper_scenario.yaml's list, the estimators and the true rates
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
    - uav.p
    - uav.q
    - uav.r
    - uav.psi_dot
    - uav.gps_?
    - ahrs.*
    - altimeter.*
