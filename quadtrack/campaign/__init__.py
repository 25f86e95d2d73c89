"""Monte Carlo and parameter campaigns: many runs of one base config, on Dask
(``quadtrack sweep``, docs/campaigns.md), on top of the co-simulation core and the mission.

The flow, one module a step (each imports only the ones before it)::

    spec -> tasks -> executor -> store -> report

* :mod:`.spec`: the campaign file -> a checked :class:`~.spec.Campaign` (base config, runs,
  campaign seed, fixed ``set``, ``vary`` draws of :mod:`.draws`, ``grid``, success criterion);
  run ``i`` is a ``--set`` list derived from ``(campaign seed, i)`` only;
* :mod:`.runner`: runs -> tasks (plain data) and one task -> one co-simulation in a worker
  process -> its record (status, error, every mission metric);
* :mod:`.executors`: where the tasks run: in this process one after another, or on a Dask
  ``LocalCluster`` or cluster (a dead worker gives a ``crashed`` record);
* :mod:`.store`: ``<out>/runs.jsonl``, one fsync'd JSON line per finished run (what a rerun
  with the same ``--out`` resumes from);
* :mod:`.report`: from the records, the table (CSV, Parquet), the summary (JSON, Markdown)
  and the figures;
* :mod:`.sweep`: ``sweep()``, the whole flow, and ``campaign.json``.

``distributed`` (Dask) is imported only when a Dask executor is made.

Entry points: ``quadtrack.campaign.sweep.sweep(path, ...)`` and
``quadtrack.campaign.spec.load_campaign(path)`` (not re-exported here: a function named
like its module would hide the module).
"""
