# paper_ideal.yaml with vision from pixels: each frame the Camera renders its 640 x 480 grey image
# (textured ground, the dark 0.4 m target, image noise of 2 grey levels) and detects the
# target's four vertices in it (docs/rendering.md) instead of projecting them exactly. Its
# outputs keep their names and meaning, so the VisionEstimator and everything downstream are
# unchanged. The geometric camera's pixel noise (pixel_noise) is not used with render: 1:
# the image noise and the detector's sub-pixel fit take its place.
#
# The detector knows only what the UAV knows (docs/rendering.md "Detector"): its size prior
# from the altimeter (uav.alt) and its levelling from the attitude the IMU reports
# (uav.imu_phi, uav.imu_theta), prior_source 1; neither the target's contrast nor the blur.
#
# On the idealized sensors (paper_ideal.yaml, which was paper.yaml when this was written): the
# realistic suite (paper.yaml, configs/parts/realistic.yaml) wires the same priors from its
# altimeter and attitude estimator already, so on it the connections below are not needed.
extends: paper_ideal.yaml

components:
  camera:
    parameters:
      render: 1
      scene_seed: 7
      contrast: -70.0     # [grey levels] a dark target on a ground of mean 140
      image_noise: 2.0    # [grey levels]
      blur: 0.0           # [px]
      prior_source: 1     # the altimeter and the attitude estimate, not the true pose

connections:
  add:
    - uav.alt -> camera.alt_prior
    - uav.imu_phi -> camera.phi_prior
    - uav.imu_theta -> camera.theta_prior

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
    - camera.vis?
    - camera.visible
    - camera.detected
    - camera.detection_confidence
    - camera.scene_*        # the target pose the decoys are placed around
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
