# paper.yaml with every component at its natural rate instead of all at 1 ms:
# the plant and the SMC at 1 ms (inner attitude loop), the guidance at 100 Hz, the target at
# 100 Hz, the camera and the vision estimator at one frame per 33 ms (30.3 frames/s: the
# camera's frame period must be a whole number of its steps). The trajectories stay within a
# few centimetres of paper.yaml's (benchmarks/bench_mission.py compares them).
extends: paper.yaml

components:
  target:
    multiple: 10
  camera:
    multiple: 33
    parameters:
      frame_rate: 30.303030303030305   # 1 / 0.033 s
  vision:
    multiple: 33
  guidance:
    multiple: 10
