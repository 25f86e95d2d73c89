"""What the FMI adapter adds to pythonfmu's ``modelDescription.xml``, from the variable table
(plain XML, no pythonfmu import): the units with their SI base units, and the model
structure with its dependencies.

* Units: every Real variable has one; a dimensionless quantity has the unit ``"1"``
  (:func:`unit_of`). ``UnitDefinitions`` lists each unit used, with its ``BaseUnit``
  exponents of the SI base units (kg, m, s, A, rad) where it is an SI unit
  (:data:`BASE_UNITS`); pixels, and the noise densities per sqrt(Hz) (a half power), are not,
  and are declared without one.
* Bounds: a variable with ``low`` or ``high`` (:class:`~fmus.model.Var`) carries them as
  ``min`` and ``max`` on its type element, and its description ends with them in words
  ("number of decoys (0 to 64)"): :func:`add_bounds`, :func:`described`.
* Model structure: none of the models has direct feedthrough (an output changes only in a
  step), so every output's ``Unknown`` in ``Outputs`` declares ``dependencies=""``; outputs
  are ``initial="calculated"`` (their values exist once the model is initialized from its
  parameters and inputs), so each is an ``InitialUnknown`` that depends on the inputs and
  parameters (FMI 2.0 section 2.2.8).
"""

from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from ..model import INPUT, OUTPUT, PARAMETER, Var

DIMENSIONLESS = "1"
#: Unit -> its exponents of the SI base units (FMI 2.0 ``BaseUnit`` attributes).
BASE_UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "m": {"m": 1},
    "kg": {"kg": 1},
    "s": {"s": 1},
    "rad": {"rad": 1},
    "1/s": {"s": -1},
    "1/s2": {"s": -2},
    "1/s3": {"s": -3},
    "Hz": {"s": -1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.s2": {"kg": 1, "m": 1},  # thrust coefficient: N per (rad/s)^2
    "N.m.s2": {"kg": 1, "m": 2},  # drag torque and friction coefficients
    "N.s/m": {"kg": 1, "s": -1},  # translational drag
    "kg.m2": {"kg": 1, "m": 2},
    "T": {"kg": 1, "s": -2, "A": -1},  # tesla: the magnetometer's field
}


def unit_of(var: Var) -> str:
    """The unit written for ``var``: its own, ``"1"`` for a dimensionless Real, none else."""
    if var.type is not float:
        return ""
    return var.unit or DIMENSIONLESS


def described(var: Var) -> str:
    """The description written for ``var``: its own, with its bounds in words if it has any."""
    bounds = var.bounds_text
    if not bounds:
        return var.description
    unit = f" {var.unit}" if var.unit and var.unit != DIMENSIONLESS else ""
    return f"{var.description} ({bounds}{unit})"


def add_bounds(root: Element, variables, fmi3: bool) -> None:
    """Write each bounded variable's ``min`` and ``max`` onto its element of ``root`` (FMI
    2.0: the type element inside its ``ScalarVariable``; FMI 3.0: the variable's element)."""
    bounded = {v.name: v for v in variables if v.low is not None or v.high is not None}
    for element in root.find("ModelVariables"):
        var = bounded.get(element.get("name"))
        if var is None:
            continue
        target = element if fmi3 else element[0]
        for attribute, value in (("min", var.low), ("max", var.high)):
            if value is not None:
                target.set(attribute, repr(var.type(value)))


def unit_definitions(variables) -> Element | None:
    """``<UnitDefinitions>`` for the units of ``variables`` (None if there are none)."""
    units = sorted({unit_of(v) for v in variables} - {""})
    if not units:
        return None
    definitions = Element("UnitDefinitions")
    for unit in units:
        element = SubElement(definitions, "Unit", name=unit)
        base = BASE_UNITS.get(unit)
        if base is not None:
            SubElement(element, "BaseUnit", {k: str(v) for k, v in base.items()})
    return definitions


def model_structure(variables, references: dict[str, int] | None = None) -> Element:
    """``<ModelStructure>``: outputs without direct feedthrough, and the initial unknowns
    depending on the inputs and parameters.

    FMI 2.0 (``references`` None): ``Outputs`` and ``InitialUnknowns`` of ``Unknown`` elements
    by ``index``, the 1-based positions of ``variables`` in the model description. FMI 3.0:
    ``Output`` and ``InitialUnknown`` elements by ``valueReference`` (``references``: name ->
    value reference)."""
    fmi3 = references is not None
    key = references if fmi3 else {v.name: i + 1 for i, v in enumerate(variables)}
    attribute = "valueReference" if fmi3 else "index"
    outputs = [v for v in variables if v.causality == OUTPUT]
    known = " ".join(str(key[v.name]) for v in variables if v.causality in (INPUT, PARAMETER))
    structure = Element("ModelStructure")
    for group, element, dependencies in (
        ("Outputs", "Output", ""),
        ("InitialUnknowns", "InitialUnknown", known),
    ):
        if not outputs:
            break
        parent = structure if fmi3 else SubElement(structure, group)
        for v in outputs:
            SubElement(
                parent,
                element if fmi3 else "Unknown",
                {attribute: str(key[v.name]), "dependencies": dependencies},
            )
    return structure
