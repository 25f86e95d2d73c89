"""The quadrotor's physical constants as FMI parameters: one table for the plant and for the
controllers' nominal models: Bouabdallah's OS4 set (docs/conventions.md, "Default numbers
and where they come from"), but for the translational drag: the rotors' drag, linear in the
velocity relative to the air, 0.2 N s/m (a quadrotor of this size has 0.1-0.3; the OS4's
5.567e-4 and 6.354e-4, which configs/paper_scenario.yaml keeps, make a 0.65 kg vehicle coast
for twenty minutes). The rotor limits bound the thrust to ``4 b [w_min^2, w_max^2]`` = 0 to
12.8 N (1.75 times the weight of the paper's plant, 15 % heavier than 0.65 kg) and the roll
and pitch torques to ``l b (w_max^2 - w_min^2)`` = 0.74 N m.

The plant (``Quadrotor``) and a controller (``SlidingModeController``, ``PidController``)
carry the same names, so that a +/-15 % mismatch between them is a parameter change.
"""

from __future__ import annotations

from ..model import PARAMETER, Var

# name, default, description, unit
CONSTANTS = (
    ("m", 0.65, "mass", "kg"),
    ("l", 0.23, "distance from the centre of mass to a rotor", "m"),
    ("Ixx", 7.5e-3, "moment of inertia about x_body", "kg.m2"),
    ("Iyy", 7.5e-3, "moment of inertia about y_body", "kg.m2"),
    ("Izz", 1.3e-2, "moment of inertia about z_body", "kg.m2"),
    ("Jr", 6e-5, "rotor inertia", "kg.m2"),
    ("b", 3.13e-5, "thrust coefficient, F = b w^2 (eq 1)", "N.s2"),
    ("d", 7.5e-7, "drag torque coefficient, delta = d w^2 (eq 2)", "N.m.s2"),
    ("kfax", 5.567e-4, "aerodynamic friction about x_body", "N.m.s2"),
    ("kfay", 5.567e-4, "aerodynamic friction about y_body", "N.m.s2"),
    ("kfaz", 6.354e-4, "aerodynamic friction about z_body", "N.m.s2"),
    ("kftx", 0.2, "translational drag along x, on the air-relative velocity", "N.s/m"),
    ("kfty", 0.2, "translational drag along y, on the air-relative velocity", "N.s/m"),
    ("kftz", 0.2, "translational drag along z, on the air-relative velocity", "N.s/m"),
)


def airframe_parameters(nominal: bool = False, rotor_note: str = "") -> tuple[Var, ...]:
    """The constants, gravity and the rotor speed limits as parameters.

    ``nominal``: the controller's own copy (descriptions say so). ``rotor_note`` ends the
    description of the rotor limits (e.g. "inputs are clipped").
    """
    prefix = "nominal " if nominal else ""
    note = f" ({rotor_note})" if rotor_note else ""
    return (
        *(
            Var(name, PARAMETER, value, prefix + text, unit)
            for name, value, text, unit in CONSTANTS
        ),
        Var("g", PARAMETER, 9.81, "gravitational acceleration", "m/s2"),
        Var("w_min", PARAMETER, 0.0, f"lowest rotor speed{note}", "rad/s"),
        Var("w_max", PARAMETER, 320.0, f"highest rotor speed{note}", "rad/s"),
    )
