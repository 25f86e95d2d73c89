"""The paper's mission on top of the co-simulation core: the ``mission:`` config section
(:mod:`.spec`), its metrics (:mod:`.metrics`), the paper's figures (:mod:`.figures`) and the
outputs of a run folder (:mod:`.outputs`: metrics.json, plot, compare, animate)."""
