"""quadtrack's FMUs: pure model classes (plain Python) and the FMI adapter that wraps them.

``MODELS`` maps each FMI model name to its pure model class ("module:Class", modules relative
to this package). ``quadtrack build`` turns each entry into ``build/fmus/<ModelName>.fmu``.
"""

MODELS: dict[str, str] = {
    "Quadrotor": "quadrotor:QuadrotorModel",
    "SlidingModeController": "controller:SlidingModeControllerModel",
    "PidController": "pid_controller:PidControllerModel",
    "MissionGuidance": "guidance:MissionGuidanceModel",
    "GroundTarget": "target:GroundTargetModel",
    "Camera": "camera:CameraModel",
    "VisionEstimator": "vision_estimator:VisionEstimatorModel",
}
