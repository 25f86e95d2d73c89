"""FMI slaves: archives, types, the per-version table (``versions``), the failure protocol
(``protocol``), one slave class for FMI 2.0 and 3.0 (``slave``), in-process models
(``model_slave``)."""
