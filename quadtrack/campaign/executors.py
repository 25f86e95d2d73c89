"""Executors: where a campaign's tasks run. Each has ``run(tasks)``, which yields one record
per task as the runs finish (in any order), and ``close()``.

* :class:`Sequential`: in this process, one run after another (``workers=0``), no Dask;
* :class:`Dask`: a ``LocalCluster`` of worker processes (one thread each) on this machine, or
  the Dask cluster at a scheduler address. A task whose worker process died (Dask raises e.g.
  ``KilledWorker``) gives a record with status ``crashed`` instead of stopping the campaign.

``distributed`` is imported only when a :class:`Dask` executor is made.
"""

from __future__ import annotations

from orchestrator.errors import ConfigError

from .runner import TASK_KEYS, error_text, execute_run

#: Seconds to wait for a Dask scheduler at an address before saying it cannot be reached.
CONNECT_TIMEOUT = 10


class Sequential:
    """In-process execution, one run after another (``workers=0``)."""

    def run(self, tasks):
        for task in tasks:
            yield execute_run(task)

    def close(self):
        pass


class Dask:
    """Runs on a fresh ``LocalCluster`` of ``workers`` processes, or on the cluster at
    ``scheduler`` (``tcp://host:port``) when given."""

    def __init__(self, workers: int, scheduler: str | None):
        from distributed import Client, LocalCluster

        self.cluster = None
        self.futures = []
        if scheduler:
            try:
                self.client = Client(scheduler, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError, ValueError) as error:
                raise ConfigError(f"--scheduler {scheduler}: cannot reach a Dask scheduler "
                                  f"there ({error_text(error)})") from None  # fmt: skip
            return
        import logging
        import signal
        import threading

        # The workers must not see Ctrl-C (a terminal sends it to the whole process group,
        # and each would print a KeyboardInterrupt traceback): SIGINT is ignored while they
        # start, and an ignored signal stays ignored in a child (through fork and exec). It
        # is also blocked here meanwhile: Linux keeps a blocked signal pending even when it
        # is ignored, so that a Ctrl-C during those seconds is delivered, and stops the
        # sweep, once the handler is back; one during the runs stops it in run().
        main = threading.current_thread() is threading.main_thread()
        previous = mask = None
        if main:
            mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        started = False
        try:
            self.cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port: never clashes with another cluster
                silence_logs=logging.ERROR,  # its warnings on a Ctrl-C are not ours to show
            )
            self.client = Client(self.cluster)
            started = True
        except BaseException:
            self.close()
            raise
        finally:
            if main:
                signal.signal(signal.SIGINT, previous)
                try:
                    signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a pending Ctrl-C: here
                except BaseException:
                    if started:
                        self.close()
                    raise


    def run(self, tasks):
        from distributed import as_completed

        by_future = {}
        for task in tasks:
            future = self.client.submit(execute_run, task, pure=False, key=f"run-{task['index']}")
            by_future[future] = task
        self.futures = list(by_future)
        for future in as_completed(self.futures):
            task = by_future[future]
            try:
                yield future.result()
            except Exception as error:  # noqa: BLE001 - e.g. KilledWorker: the process died
                record = {k: task[k] for k in TASK_KEYS}
                record.update(
                    status="crashed",
                    error=f"{type(error).__name__}: {error_text(error)}",
                    metrics={},
                    wall_time=None,
                    worker="",
                )
                yield record

    def close(self):
        # Bounded waits: after a Ctrl-C (SIGINT to the whole process group) the worker
        # processes may be gone already and the nannies would be waited for forever.
        try:
            if self.futures:
                self.client.cancel(self.futures)
            self.client.close(timeout=5)
        except Exception:  # noqa: BLE001 - closing: nothing more to do
            pass
        if self.cluster is not None:
            try:
                self.cluster.close(timeout=10)
            except Exception:  # noqa: BLE001
                pass
