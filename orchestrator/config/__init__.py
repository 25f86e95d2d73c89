"""A config (YAML file, SSP archive or dict) -> a checked, frozen
:class:`orchestrator.structure.System`, every problem reported at once, before any FMU loads.

* :mod:`.loader`: YAML files, ``extends``/``include``, ``--set`` overrides, which file set
  each key;
* :mod:`.checks`: the experiment, the components and their values (:func:`load`);
* :mod:`.wiring`: connections, record and events.
"""

from .checks import check_system, load

__all__ = ["load", "check_system"]
