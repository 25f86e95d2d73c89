"""The ``mission:`` section of a config: which components play which role, and the settings
of the metrics and figures, stated once.

``mission: {roles: {uav: name, ...}, figures: true, lock_radius: 0.3, settle: 20,
in_view_settle: 10}`` is checked at load (:func:`check_section`): every role must name a
component that has the variables the metrics and figures read. After a completed run the
section writes ``metrics.json`` and, unless ``figures: false``, the paper's figures
(``quadtrack.mission.outputs.SECTION``).

What the metrics need from the system (the camera's frame rate and its mount on the body,
the guidance's search centre, the controller's boundary layers, the estimator's reference
point) is read from the loaded components' values (a system parameter bound to them
included), else from the start values of their FMUs' model descriptions; the defaults of
:class:`MissionSpec` are those of the project's models (``fmus.camera``, ``fmus.guidance``),
never a copy.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from fmus.camera import CameraModel
from fmus.guidance import MissionGuidanceModel
from orchestrator.problems import Problems, close

#: The component names of the roles in configs/paper.yaml.
DEFAULT_ROLES = {
    "uav": "uav",
    "target": "target",
    "camera": "camera",
    "vision": "vision",
    "guidance": "guidance",
    "controller": "controller",
}
#: The variables each role's component must have (read by the metrics and figures).
REQUIRED = {
    "uav": ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "w1_actual", "w2_actual",
            "w3_actual", "w4_actual"),
    "target": ("xt", "yt", "vxt", "vyt"),
    "camera": ("in_cca", "visible", "frame"),
    "vision": ("ex", "ey", "ez", "dex", "dey", "dez", "z_rel", "z_d", "valid"),
    "guidance": ("phase",),
    "controller": ("U2", "U3", "U4"),
}  # fmt: skip
#: What the figures read besides (quadtrack.mission.figures: the top view's coverage circles,
#: the references of Fig. 14).
FIGURE_COLUMNS = {"camera": ("x_cca", "y_cca", "r_cca"), "guidance": ("x_ref", "y_ref", "z_ref")}
KEYS = ("roles", "figures", "lock_radius", "settle", "in_view_settle")
#: The camera's parameters of its mount on the body (the camera role's) and the guidance's
#: of the search centre.
MOUNT = ("cam_x", "cam_y", "cam_z")
SEARCH_CENTRE = ("x_search", "y_search")


def _start(model, names: tuple[str, ...]) -> tuple:
    """The start values of the project model's variables ``names`` (its Var table)."""
    return tuple(model.variable(name).start for name in names)


@dataclass(frozen=True)
class MissionSpec:
    """What the metrics and figures of a mission run need."""

    roles: dict = field(default_factory=lambda: dict(DEFAULT_ROLES))
    figures: bool = True
    lock_radius: float = 0.3  # [m] true horizontal error below which the target is locked
    settle: float = 20.0  # [s] of tracking after which errors count as settled
    #: [s] of tracking after which ``in_view_share_settled`` counts the samples in view
    in_view_settle: float = 10.0
    #: [m] the camera's offset from the centre of mass in the body frame (cam_x, cam_y, cam_z)
    camera_mount: tuple = _start(CameraModel, MOUNT)
    frame_rate: float = CameraModel.variable("frame_rate").start  # [Hz] of the camera
    #: [m] the guidance's x_search, y_search
    search_centre: tuple = _start(MissionGuidanceModel, SEARCH_CENTRE)
    #: the controller switches with sign(S) (every boundary layer Phi_* is 0): the paper's
    #: Fig. 7 and 9; else Fig. 8 and 10 (quadtrack.mission.figures)
    sign_function: bool = False
    #: the VisionEstimator's position errors refer to the centre of mass (its
    #: ``com_reference``), not to the camera's optical centre (quadtrack.mission.truths)
    estimates_at_com: bool = False

    def column(self, role: str, name: str) -> str:
        return f"{self.roles[role]}.{name}"

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict | None) -> MissionSpec:
        """A spec from what :meth:`as_dict` wrote (e.g. into run.json), defaults for the rest."""
        known = {k: v for k, v in (data or {}).items() if k in cls.__dataclass_fields__}
        if "roles" in known:
            known["roles"] = {**DEFAULT_ROLES, **(known["roles"] or {})}
        for name in ("search_centre", "camera_mount"):
            if name in known:
                known[name] = tuple(known[name])
        return cls(**known)


def _value(component, name: str):
    """A parameter's value in the config, else its start value in the FMU (None when the
    component or the variable does not exist)."""
    if component is None:
        return None
    values = dict(component.values)
    if name in values:
        return values[name]
    for v in component.description.modelVariables:
        if v.name == name:
            return v.start
    return None


def _parameter(component, name: str, default: float) -> float:
    """A Real parameter's value (:func:`_value`), ``default`` when it has none."""
    value = _value(component, name)
    return default if value is None else float(value)


def _parameters(component, names: tuple[str, ...], defaults: tuple) -> tuple:
    """The Real parameters ``names`` of ``component`` (:func:`_parameter`)."""
    return tuple(_parameter(component, n, d) for n, d in zip(names, defaults))


def _flag(component, name: str) -> bool:
    """A Boolean parameter's value (:func:`_value`; an FMU's start is "true" or "false")."""
    value = _value(component, name)
    return str(value).lower() in ("true", "1") if isinstance(value, str) else bool(value)


def check_section(raw, comps: dict, check: Problems) -> MissionSpec:
    raw = check.keys(raw, KEYS, ("mission",))
    roles = {**DEFAULT_ROLES, **(raw.get("roles") or {})}
    for role, name in roles.items():
        path = ("mission", "roles", role)
        if role not in DEFAULT_ROLES:
            check.add(path, f"unknown role {role!r}{close(role, DEFAULT_ROLES)}")
        elif name not in comps:
            check.add(path, f"expected a component name, got {name!r}{close(name, comps)}")
        elif comps[name] is not None:
            missing = [v for v in REQUIRED[role] if v not in comps[name].variables]
            if missing:
                check.add(
                    path,
                    f"component {name} cannot be the mission's {role}: it has no variable "
                    f"{', '.join(missing)}",
                )
    defaults = MissionSpec()
    figures = check.boolean(raw, "figures", ("mission",), defaults.figures)
    lock_radius = check.number(raw, "lock_radius", ("mission",), defaults.lock_radius,
                               positive=True)  # fmt: skip
    durations = {}
    for key in ("settle", "in_view_settle"):
        value = check.number(raw, key, ("mission",), getattr(defaults, key))
        if value is not None and value < 0:
            check.add(("mission", key), f"expected a number >= 0 [s], got {value!r}")
            value = None
        durations[key] = getattr(defaults, key) if value is None else value
    camera = comps.get(roles.get("camera"))
    guidance = comps.get(roles.get("guidance"))
    controller = comps.get(roles.get("controller"))
    return MissionSpec(
        roles=roles,
        figures=figures is not False,
        lock_radius=lock_radius or defaults.lock_radius,
        **durations,
        camera_mount=_parameters(camera, MOUNT, defaults.camera_mount),
        frame_rate=_parameter(camera, "frame_rate", defaults.frame_rate),
        search_centre=_parameters(guidance, SEARCH_CENTRE, defaults.search_centre),
        sign_function=_switches_by_sign(controller),
        estimates_at_com=_flag(comps.get(roles.get("vision")), "com_reference"),
    )


def _switches_by_sign(controller) -> bool:
    """True for a controller with boundary layers ``Phi_*`` that are all 0 (sign(S))."""
    if controller is None:
        return False
    layers = [v.name for v in controller.description.modelVariables if v.name[:4] == "Phi_"]
    return bool(layers) and all(_parameter(controller, name, 1.0) == 0.0 for name in layers)
