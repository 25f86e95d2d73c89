# The attitude estimator in the loop, as a part to put on a full config of the paper
# scenario: ``extends: [paper_ideal.yaml, parts/ahrs.yaml]`` (this file alone is not a system).
# The AttitudeEstimator (fmus/attitude_estimator.py, docs/sensors.md) reads the Quadrotor's
# MEMS gyroscope, accelerometer and magnetometer and its GPS velocity; its attitude, rates
# and yaw rate replace the ideal AHRS (uav.imu_phi theta psi p q r psi_dot: truth plus white
# noise) at the controller, the guidance and the vision estimator. The accelerometer and the
# altimeter the guidance and the vision estimator read are left as the base has them.
# The record list replaces the base's: it is paper_scenario.yaml's, the estimator's outputs
# and the true rates (to measure its errors).
components:
  ahrs:
    fmu: AttitudeEstimator
connections:
  remove:
    - "uav.imu_* -> controller.*"
    - "uav.imu_phi -> *"
    - "uav.imu_theta -> *"
    - "uav.imu_psi -> *"
    - "uav.imu_psi_dot -> *"
  add:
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
record:
  interval: 0.01
  variables:                    # paper_scenario.yaml's list, the estimator and the true rates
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
    - uav.p                     # the estimator's, and the truth to measure it against
    - uav.q
    - uav.r
    - uav.psi_dot
    - ahrs.*
