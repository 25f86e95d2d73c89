"""quadtrack's FMUs: pure model classes (plain Python) and the FMI adapter that wraps them.

``MODELS`` maps each FMI model name to its pure model class ("module:Class", modules relative
to this package): it is the only place a model's name is stated (the FMU file name, the FMI
``modelName`` and the FMU script's class name all come from the key). ``quadtrack build``
turns each entry into ``build/fmus/<ModelName>.fmu``; :func:`model_class` imports the class.
"""

from __future__ import annotations

import importlib

MODELS: dict[str, str] = {
    "Quadrotor": "quadrotor:QuadrotorModel",
    "SlidingModeController": "controller:SlidingModeControllerModel",
    "PidController": "pid_controller:PidControllerModel",
    "MissionGuidance": "guidance:MissionGuidanceModel",
    "GroundTarget": "target:GroundTargetModel",
    "Camera": "camera:CameraModel",
    "VisionEstimator": "vision_estimator:VisionEstimatorModel",
    "Wind": "wind:WindModel",
    "AttitudeEstimator": "attitude_estimator:AttitudeEstimatorModel",
    "Altimeter": "altimeter:AltimeterModel",
}


def model_class(name: str) -> type:
    """The pure model class of the FMU ``name`` (a key of :data:`MODELS`), imported."""
    if name not in MODELS:
        raise KeyError(f"unknown FMU {name!r}; the project's FMUs are {sorted(MODELS)}")
    module, cls = MODELS[name].split(":")
    return getattr(importlib.import_module(f"{__name__}.{module}"), cls)
