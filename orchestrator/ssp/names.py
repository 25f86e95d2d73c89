"""SSP 1.0 (System Structure and Parameterization, ssp-standard.org): what export and import
share: the namespaces, the annotation types and the value formats.

:mod:`orchestrator.ssp.writer` writes a checked system as an ``.ssp`` archive that other FMI
tools load (libcosim/libcosimpy, fmpy, ecos); :mod:`orchestrator.ssp.reader` reads an ``.ssp``
written by any tool into a config dict (``orchestrator.config.load("system.ssp")``).
"""

from __future__ import annotations

import math

from ..fmi.types import TYPES

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
}
OSP_TYPE = "com.opensimulationplatform"
#: The annotation that carries the config keys SSP has no element for (JSON), and its
#: namespace: the core's own, ignored by other tools.
CONFIG_TYPE = "org.fmi-orchestrator.config"
CONFIG_NS = "urn:fmi-orchestrator:ssp:config"
FMU_TYPE = "application/x-fmu-sharedlibrary"
#: The name of every component's parameter set. Tools that apply sets by name (ecos:
#: ``--parameterSet initialValues``) then apply all of them with one name; libcosim and
#: this master apply every bound set.
PARAMETER_SET = "initialValues"


def entry_name(text: str) -> str:
    """``text`` as an archive entry name that strict URI readers accept: letters, digits,
    ``.``, ``_`` and ``-`` (anything else, spaces too, becomes ``_``)."""
    name = "".join(c if c.isascii() and (c.isalnum() or c in "._-") else "_" for c in text)
    return name.strip(".") or "_"


def qname(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def real_text(value: float) -> str:
    return repr(float(value))


def ssp_type(fmi_type: str) -> str:
    """The SSP 1.0 type (``ssc:Real`` ...) of an FMI 2.0 or 3.0 variable type: its family
    (a Float64 is an ssc:Real, an Int16 an ssc:Integer)."""
    return TYPES[fmi_type].family


def value_text(kind: str, value) -> str:
    """``value`` of the FMI type ``kind`` as an SSP attribute value."""
    family = ssp_type(kind) if kind in TYPES else kind
    if family == "Real":
        return real_text(value)
    if family in ("Integer", "Enumeration"):
        return str(int(value))
    if family == "String":
        return str(value)
    return "true" if value else "false"


def step_size_hint(multiple: int, step: float) -> float:
    """``multiple * step`` as a double that libcosim turns into exactly ``multiple`` base
    steps (it truncates seconds to integer nanoseconds, then divides, rounding down)."""
    base = int(step * 1e9)
    hint = multiple * step
    while int(hint * 1e9) < multiple * base:
        hint = math.nextafter(hint, math.inf)
    return hint
