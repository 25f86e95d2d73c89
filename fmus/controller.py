"""Multi-loop sliding mode controller with exponential reaching law (section 3.2-3.3, Fig. 3).

Signs as resolved in docs/conventions.md ("The paper's errata and how each is resolved"):
every error is desired minus actual, ``e = x_d - x``, and every loop uses the sliding surface
(eq 12-13)

    S = e' + lambda e.

For the control model ``x'' = f(x) + g(x) U + d`` (eq 14-15) we have
``S' = x_d'' - f - g U - d + lambda e'``; imposing the exponential reaching law
``S' = -K sat(S/Phi) - q S`` (eq 21) with the disturbance bound D (eq 18, 25) gives

    U = (1/g) (x_d'' - f + lambda e' + (K + D) sat(S/Phi) + q S)                 (eq 22, 24)

with ``sat(s) = clip(s, -1, 1)`` (boundary layer Phi; Phi = 0 is the paper's ``sign``).
:func:`reaching_law` computes S and the bracket for one loop; every loop below applies it.

Outer loop (translation, inertial frame, eq 10 and 26). The paper takes the target's
acceleration x_d'' as unknown and leaves it to D (eq 23-25), i.e. x_d'' = 0; here it is the
inputs ``ddx_d ddy_d ddz_d`` (the guidance's estimate, docs/control.md), 0 when unconnected,
which is the law as printed to the bit. With the drag terms from the measured velocity:

    a_z = g + (kftz/m) vz + z_d'' + lambda_z ez' + (K_z + D_z) sat(S_z/Phi_z) + q_z S_z
    U1  = m a_z / (cos(phi) cos(theta))                                          (eq 26)
    a_x = (kftx/m) vx + x_d'' + lambda_x ex' + (K_x + D_x) sat(S_x/Phi_x) + q_x S_x
    ux  = m a_x / U1,   uy likewise                                               (eq 26)

The horizontal thrust direction (ux, uy) is scaled down (direction kept) to at most
``sin(tilt_max)``, then eq (11) gives the attitude references with the arcsin arguments clamped:

    phi_ref   = arcsin(ux sin(psi) - uy cos(psi))                                 (eq 11)
    theta_ref = arcsin((ux cos(psi) + uy sin(psi)) / cos(phi_ref))                (eq 11)

Eq (11) is written with psi_d; the measured psi is used here, which inverts eq (8) at the
heading the vehicle actually has (the two coincide once the yaw loop has converged).

Inner loop (attitude, eq 26 with the U2/U3 swap of the print corrected: U2 is roll, U3 pitch),
with the small-angle kinematics of eq (9) (Euler rates = body rates) and the references' own
derivatives taken as zero: ``e_phi = phi_ref - phi``, ``e_phi' = -p``, and

    U2 = Ixx [lambda_phi e_phi' + (K+D) sat(S_phi/Phi) + q S_phi]
         - (Iyy - Izz) q r + Jr Wr q + kfax p |p|                                  (eq 26)
    U3 = Iyy [ ... theta ... ] - (Izz - Ixx) p r - Jr Wr p + kfay q |q|            (eq 26)
    U4 = Izz [ ... psi ... ]   - (Ixx - Iyy) p q + kfaz r |r|                      (eq 26)

(the plant's torque is U2 itself: eq 3 already carries l, so b1 = 1/Ixx). Wr is the rotor
speed sum of eq (7) from the rotor speeds this controller commanded at its previous step.

Rotor mixing inverts eq (3) and clips to [w_min, w_max] with the priority
roll/pitch torque > thrust > yaw torque (see :func:`mix`). The model parameters (m, Ixx, ...)
are the controller's own nominal copy, named as the plant's, so that a plant/controller
mismatch is a parameter change.
"""

from __future__ import annotations

import math
from operator import attrgetter, itemgetter

from .kernels import smc as _smc
from .kernels.smc import attitude_references, mix, reaching_law, sat
from .model import (
    OUTPUT,
    PARAMETER,
    Model,
    Var,
    inputs,
    outputs,
    require,
    require_non_negative,
    require_positive,
)
from .parts.airframe import airframe_parameters

#: Loops and their default gains (lambda, K, q, D, Phi): the prototype's values
#: (docs/conventions.md, "Default numbers and where they come from"; z: docs/control.md).
LOOPS = ("x", "y", "z", "phi", "theta", "psi")
DEFAULT_GAINS = {
    "x": (1.0, 0.6, 1.0, 0.0, 0.3),
    "y": (1.0, 0.6, 1.0, 0.0, 0.3),
    "z": (2.0, 1.0, 3.0, 1.5, 0.15),
    "phi": (12.0, 5.0, 15.0, 0.0, 0.08),
    "theta": (12.0, 5.0, 15.0, 0.0, 0.08),
    "psi": (5.0, 1.0, 6.0, 0.0, 0.08),
}
#: loop -> getter of its gains (lambda, K, D, Phi, q) from a model, in reaching_law's order
_GAINS = {
    loop: attrgetter(f"lambda_{loop}", f"K_{loop}", f"D_{loop}", f"Phi_{loop}", f"q_{loop}")
    for loop in LOOPS
}
__all__ = [  # the kernel's plain-float functions, used here and by the PID controller
    "attitude_references", "mix", "reaching_law", "sat",
    "thrust_command", "attitude_torques", "write_commands", "check_nominal_model",
    "start_variation", "add_variation",
]  # fmt: skip

#: getters of the nominal model's tuples the kernel takes (fmus.kernels.smc.law); of a
#: model's attribute dictionary: its inputs and its parameters, each in one call
_law_inputs = itemgetter(*_smc.INPUTS)
_law_params = itemgetter(*_smc.PARAMS)
_inertia = attrgetter("Ixx", "Iyy", "Izz", "Jr")
_friction = attrgetter("kfax", "kfay", "kfaz")


#: the unit of each loop's error
LOOP_UNITS = {"x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad"}


def _gain_vars():
    out = []
    for loop in LOOPS:
        lam, k, q, dd, phi = DEFAULT_GAINS[loop]
        unit = LOOP_UNITS[loop]
        out += [
            Var(f"lambda_{loop}", PARAMETER, lam, f"sliding surface slope, {loop} loop (eq 12)",
                "1/s", tunable=True),
            Var(f"K_{loop}", PARAMETER, k, f"constant reaching rate, {loop} loop (eq 21)",
                f"{unit}/s2", tunable=True),
            Var(f"q_{loop}", PARAMETER, q, f"proportional reaching rate, {loop} loop (eq 21)",
                "1/s", tunable=True),
            Var(f"D_{loop}", PARAMETER, dd, f"disturbance bound D, {loop} loop (eq 18, 25)",
                f"{unit}/s2", tunable=True),
            Var(f"Phi_{loop}", PARAMETER, phi,
                f"boundary layer of sat(S/Phi), {loop} loop; 0 = sign(S)", f"{unit}/s",
                tunable=True),
        ]  # fmt: skip
    return tuple(out)


VARIABLES = (
    *inputs("error desired minus actual, inertial frame (eq 13)", "ex ey ez", "m"),
    *inputs("rate of the error, inertial frame (eq 13)", "dex dey dez", "m/s"),
    Var("psi_d", "input", 0.0, "desired yaw", "rad"),
    *inputs("measured attitude (IMU)", "phi theta psi", "rad"),
    *inputs("measured body rates (IMU)", "p q r", "rad/s"),
    *inputs("measured velocity, inertial frame (GPS; the drag term)", "vx vy vz", "m/s"),
    *inputs(
        "desired acceleration x_d'' of eq (22), inertial frame; 0: the law as printed",
        "ddx_d ddy_d ddz_d",
        "m/s2",
    ),
    # nominal model (the controller's own copy; names as the plant's)
    *airframe_parameters(nominal=True, rotor_note="commanded"),
    Var(
        "tilt_max",
        PARAMETER,
        0.35,
        "largest tilt of the attitude references (eq 11)",
        "rad",
        tunable=True,
    ),  # fmt: skip
    *_gain_vars(),
    *(
        Var(
            f"lambda_i_{loop}",
            PARAMETER,
            0.0,
            f"integral slope of the sliding surface S = e' + lambda e + lambda_i int(e), "
            f"{loop} loop; 0: the surface as printed (eq 13)",
            "1/s2",
            tunable=True,
        )
        for loop in "xyz"
    ),
    *outputs("commanded rotor speed", "w1 w2 w3 w4", "rad/s"),
    Var("U1", OUTPUT, 0.0, "total thrust after mixing and clipping (eq 3)", "N"),
    Var("U2", OUTPUT, 0.0, "roll torque after mixing and clipping (eq 3)", "N.m"),
    Var("U3", OUTPUT, 0.0, "pitch torque after mixing and clipping (eq 3)", "N.m"),
    Var("U4", OUTPUT, 0.0, "yaw torque after mixing and clipping (eq 3)", "N.m"),
    Var("phi_ref", OUTPUT, 0.0, "roll reference (eq 11)", "rad"),
    Var("theta_ref", OUTPUT, 0.0, "pitch reference (eq 11)", "rad"),
    *outputs("sliding surface, translation (eq 13)", "S_x S_y S_z", "m/s"),
    *outputs("sliding surface, attitude (eq 12)", "S_phi S_theta S_psi", "rad/s"),
    *outputs(
        "total variation since the start of the torque produced at the controller's every step "
        "(sum of |U(k) - U(k-1)|: the chattering, docs/metrics.md), roll, pitch, yaw",
        "U2_total_variation U3_total_variation U4_total_variation", "N.m",
    ),
)


def check_nominal_model(model: Model) -> None:
    """Initialization check of a controller's nominal model, rotor limits and tilt limit."""
    require_positive(model, "m", "l", "Ixx", "Iyy", "Izz", "b", "d", "g", "w_max")
    require_non_negative(model, "Jr", "kfax", "kfay", "kfaz", "kftx", "kfty", "kftz", "w_min")
    require(model.w_max > model.w_min, "w_max", f"> w_min ({model.w_min})", model.w_max)
    require(0.0 < model.tilt_max < 0.5 * math.pi, "tilt_max", "in (0, pi/2)", model.tilt_max)


def thrust_command(model: Model, a_z: float) -> tuple[float, float]:
    """Total thrust for the vertical acceleration demand ``a_z`` (gravity included), eq (26)::

        U1 = m max(a_z, 0) / max(cos(phi) cos(theta), 1/2)

    (thrust cannot pull downwards; the tilt division stays bounded), clipped to the rotors'
    range ``4 b [w_min^2, w_max^2]``. Returns ``(U1, clip)``: ``clip`` is +1 when the demand
    was above the range, -1 below it, 0 inside. ``model`` gives m, b, the rotor limits and
    the measured phi, theta.
    """
    return _smc.thrust(a_z, model.phi, model.theta, model.m, model.b, model.w_min, model.w_max)


def attitude_torques(model: Model, v_phi: float, v_theta: float, v_psi: float):
    """Torques from the attitude loops' acceleration demands and the rigid-body terms (eq 26,
    with the print's U2/U3 swap corrected: U2 is roll, U3 pitch)::

        U2 = Ixx v_phi   - (Iyy - Izz) q r + Jr Wr q + kfax p |p|
        U3 = Iyy v_theta - (Izz - Ixx) p r - Jr Wr p + kfay q |q|
        U4 = Izz v_psi   - (Ixx - Iyy) p q + kfaz r |r|

    ``Wr = -w1 + w2 - w3 + w4`` (eq 7) from the rotor speeds the controller commanded at its
    previous step (``model._w``); p, q, r, the inertias and the friction are the model's.
    """
    return _smc.torques(
        v_phi, v_theta, v_psi, (model.p, model.q, model.r), _inertia(model), _friction(model),
        model._w,
    )  # fmt: skip


def write_commands(model: Model, U1, U2, U3, U4, phi_ref, theta_ref, surfaces) -> tuple:
    """Mix the wrenches into rotor speeds (:func:`mix`) and write a controller's outputs:
    rotor speeds, the wrenches actually produced, the attitude references and the six
    ``S_*`` values (``surfaces``, loops in :data:`LOOPS` order). Returns the produced
    ``(U1, U2, U3, U4)``."""
    w1, w2, w3, w4, U1, U2, U3, U4 = mix(  # (eq 3 inverted)
        U1, U2, U3, U4, model.b, model.l, model.d, model.w_min, model.w_max
    )
    model._w = (w1, w2, w3, w4)
    model.w1, model.w2, model.w3, model.w4 = w1, w2, w3, w4
    model.U1, model.U2, model.U3, model.U4 = U1, U2, U3, U4
    model.phi_ref, model.theta_ref = phi_ref, theta_ref
    model.S_x, model.S_y, model.S_z, model.S_phi, model.S_theta, model.S_psi = surfaces
    return U1, U2, U3, U4


def start_variation(model: Model) -> None:
    """The ``U?_total_variation`` outputs at 0, no torque remembered yet (at instantiation)."""
    model._last_torques = None
    model.U2_total_variation = model.U3_total_variation = model.U4_total_variation = 0.0


def add_variation(model: Model) -> None:
    """Add ``|U_i(k) - U_i(k-1)|`` (i = 2, 3, 4) of this step's produced torques to the
    ``U?_total_variation`` outputs (the first call, at initialization, only remembers them).

    Summed at the controller's own step (1 kHz), the chattering metric of docs/metrics.md
    sees every switch of the law; a 100 Hz recording of U would alias it."""
    torques = (model.U2, model.U3, model.U4)
    last = model._last_torques
    if last is not None:
        model.U2_total_variation += abs(torques[0] - last[0])
        model.U3_total_variation += abs(torques[1] - last[1])
        model.U4_total_variation += abs(torques[2] - last[2])
    model._last_torques = torques


class SlidingModeControllerModel(Model):
    """ERL sliding mode controller of Fig. 3: outer position loop, inner attitude loop, mixer."""

    description = "ERL sliding mode controller (ICINCO 2022, section 3.2-3.3) with rotor mixing"
    VARIABLES = VARIABLES
    #: the compiled-or-pure modules that compute this model (fmus.kernels)
    KERNELS = (_smc,)

    def initialize(self) -> None:
        check_nominal_model(self)
        for loop in LOOPS:
            require_positive(self, f"lambda_{loop}")
            require_non_negative(self, f"K_{loop}", f"q_{loop}", f"D_{loop}", f"Phi_{loop}")
        require_non_negative(self, "lambda_i_x", "lambda_i_y", "lambda_i_z")
        self._w = (0.0, 0.0, 0.0, 0.0)
        self._integrals = (0.0, 0.0, 0.0)
        start_variation(self)
        self._compute(0.0)

    def step(self, t: float, dt: float) -> None:
        self._compute(dt)

    def _compute(self, dt: float) -> None:
        values = self.__dict__
        outputs = _smc.law(_law_inputs(values), _law_params(values), self._w, self._integrals, dt)
        values.update(zip(_smc.OUTPUTS, outputs))
        self._w = outputs[:4]
        self._integrals = outputs[16:19]
        add_variation(self)
