# paper_rendered.yaml with three decoys on the ground near the target's path, as dark as the
# target: a thin rectangle, a large square and a disc about as wide as the target
# (estimators.imaging.scene.place_decoys). The Camera places them when it initializes, 0.9 to 2 m from
# the target's start position and at least 0.7 m from its start line and from each other
# (fmus/parts/image_sensor.py, docs/camera_and_target.md). The target's 6 m circle brings it past
# them about every 31 s; the closest decoy's edge passes within about 0.1 m of the target's
# (the others 0.6 m and 1.3 m), inside the detector's search region around the last detection.
# Same texture and noise as paper_rendered.yaml (scene_seed 7). The detector must keep the
# target, not a decoy.
extends: paper_rendered.yaml

components:
  camera:
    parameters:
      decoys: 3
      decoy_ring_min: 0.9    # [m] from the target's start position
      decoy_ring_max: 2.0    # [m]
      decoy_clearance: 0.7   # [m] from the target's start line and from each other
