# paper_rendered.yaml with a target that has an identity and decoys that look like it: the
# target is the coded square (target_code 0: a 3 x 3 code in its dark border,
# estimators/imaging/fiducial.py), and two squares identical to it in outline, carrying other
# codes of the family, lie on its path (twins: on the 6 m circle it walks, turning left, in
# the first 12 m ahead of its start), so that it walks over them; three other decoys as dark
# as the target (a thin rectangle, a large square and a disc about as wide as the target,
# estimators.imaging.decoys.place_decoys) lie 0.9 to 2 m from its start, at least 0.7 m from
# its start line and from each other. The Camera places them at its first step
# (fmus/parts/image_sensor.py). Same texture and noise as paper_rendered.yaml (scene_seed 7).
# The detector must keep the target, never a twin: it reads the code when the code cells are
# at least 1.5 px, and falls back to the outline and the gate around its last detection
# below that (docs/rendering.md "The coded target").
extends: paper_rendered.yaml

components:
  camera:
    parameters:
      target_code: 0
      decoys: 3
      decoy_ring_min: 0.9    # [m] from the target's start position
      decoy_ring_max: 2.0    # [m]
      decoy_clearance: 0.7   # [m] from the target's start line and from each other
      twins: 2
      twin_turn_radius: 6.0  # [m] the target's circle (speed 1.2 m/s / turn rate 0.2 rad/s)
      twin_path_length: 12.0 # [m]
