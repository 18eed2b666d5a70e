"""The validation cases as Dask tasks: in parallel processes, or on a cluster.

The cases of :mod:`raildyn.validation.cases` are independent (each builds its own
models and writes its own figures), so, as the parameter sweeps of
:mod:`raildyn.studies.sweep`, each is one Dask task that takes plain arguments (the
case's name, the figure folder and the :class:`~raildyn.validation.cases.Settings`) and
returns its :class:`~raildyn.validation.cases.CaseResult`.

Where the tasks run (``scheduler``), as in :func:`raildyn.studies.sweep.speed_sweep`:

* ``None`` or ``"processes"`` (default): local worker processes, ``workers`` of them
  (default: the machine's cores); ``workers=1`` runs the cases in this process, one
  after the other (:func:`raildyn.validation.cases.run_all`);
* ``"threads"`` or ``"synchronous"``: in this process (tests and debugging);
* a scheduler address ``"tcp://host:port"`` or a ``distributed.Client``: the cluster's
  workers (they need raildyn installed and must see ``out``).

A case that fails, with any exception, is recorded with its error (``CaseResult.error``)
and the others still run. The local processes are spawned fresh: each imports raildyn,
which points numba at this source tree's kernel cache (``raildyn._numba_cache``, through
``NUMBA_CACHE_DIR`` inherited from this process), so the compiled kernels are loaded
from disk, not compiled again in every worker; if the key kernels are cold, they are
compiled once here first (``raildyn.kernel_cache.warm_up``). Each result carries
the number of kernels its worker had to compile (``kernels_compiled``, 0 with a warm
cache) and its CPU time.

The longest cases start first (:data:`EXPECTED_WALL_S`, measured): with two workers the
total is then close to the longest case or half the sum, whichever is larger.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

from raildyn.errors import ParameterError
from raildyn.validation import cases as _cases
from raildyn.validation.cases import CaseResult, Settings, run_all, run_case

#: Wall time (s) of each case of the full setting, one quiet core, measured on this
#: machine (docs/validation.md); only the order in which the cases start depends on it.
EXPECTED_WALL_S = {
    "coach": 60.0,
    "flange": 45.0,
    "coach_curving": 30.0,
    "critical_speed": 18.0,
    "hunting_turn_no_torque": 15.0,
    "hunting_turn_braking": 10.0,
    "hunting_turn_traction": 10.0,
    "critical_speed_torque": 10.0,
    "traction_braking": 8.0,
    "heavy_braking_mu03": 6.0,
    "heavy_braking_mu01": 6.0,
    "v15": 5.0,
    "v25": 5.0,
    "linear": 5.0,
    "coach_tfr": 4.0,
    "v30": 4.0,
    "curving": 1.0,
    "conicity": 0.5,
}

LOCAL_SCHEDULERS = ("processes", "threads", "synchronous")


def compiled_kernel_count() -> int:
    """How many numba compilations this process made because the disk cache had no
    entry (the cache misses of every raildyn kernel loaded so far)."""
    numba = sys.modules.get("numba")
    if numba is None:
        return 0
    from numba.core.dispatcher import Dispatcher

    misses = 0
    for name, module in list(sys.modules.items()):
        if not name.startswith("raildyn") or module is None:
            continue
        for value in list(vars(module).values()):
            if isinstance(value, Dispatcher) and value.__module__ == name:
                stats = getattr(value, "stats", None)
                misses += sum(stats.cache_misses.values()) if stats else 0
    return misses


def case_task(name: str, out: Path, settings: Settings) -> CaseResult:
    """One case as a task: run and timed (:func:`raildyn.validation.cases.run_case`),
    any failure recorded, with the kernels its process compiled for it."""
    before = compiled_kernel_count()
    start, cpu = time.perf_counter(), time.process_time()
    try:
        case = run_case(name, out, settings)
    except Exception as exc:  # a worker must hand back a result, whatever went wrong
        case = CaseResult(name, name, error=f"{type(exc).__name__}: {exc}")
        case.wall_time = time.perf_counter() - start
        case.cpu_time = time.process_time() - cpu
    case.kernels_compiled = compiled_kernel_count() - before
    return case


def _is_cluster(scheduler) -> bool:
    if isinstance(scheduler, str):
        return "://" in scheduler
    return type(scheduler).__name__ == "Client"


def _order(names: list[str]) -> list[str]:
    """Longest expected case first (unknown cases count as long: they start early)."""
    return sorted(names, key=lambda n: -EXPECTED_WALL_S.get(n, 100.0))


def _say(progress, case: CaseResult) -> None:
    if progress is None:
        return
    rtf = case.real_time_factor
    progress(
        f"case {case.name}: {case.wall_time:.1f} s wall, {case.cpu_time:.1f} s CPU"
        + (f", real-time factor {rtf:.2f}" if rtf is not None else "")
        + (f", {case.kernels_compiled} kernels compiled" if case.kernels_compiled else "")
        + (f", FAILED: {case.error}" if case.error else "")
    )


def _warm(progress) -> None:
    """Compile the key kernels here, once, before the workers would each do it."""
    from raildyn.kernel_cache import COMPILING_MESSAGE, cache_is_cold, warm_up

    if cache_is_cold():
        if progress is not None:
            progress(COMPILING_MESSAGE)
        warm_up()


def run_cases(
    out: Path,
    settings: Settings,
    only=None,
    progress: Callable[[str], None] | None = None,
    workers: int | None = None,
    scheduler=None,
) -> list[CaseResult]:
    """Run every case (or those named in ``only``) as Dask tasks; results in the order of
    ``raildyn.validation.cases.CASES``.

    ``workers``: local processes (default the machine's cores; 1: serially in this
    process). ``scheduler``: see the module docstring.
    """
    registry = _cases.CASES  # looked up at the call: tests replace it
    names = _cases.default_cases(registry) if not only else [n for n in registry if n in set(only)]
    local = scheduler is None or scheduler in LOCAL_SCHEDULERS
    if not local and not _is_cluster(scheduler):
        raise ParameterError(
            "scheduler", scheduler,
            f"must be one of {LOCAL_SCHEDULERS}, a scheduler address (tcp://host:port) or a "
            "distributed.Client",
        )  # fmt: skip
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):  # fmt: skip
        raise ParameterError("workers", workers, "must be a whole number >= 1 (None: one per core)")
    workers = workers or os.cpu_count() or 1
    if local and (workers == 1 or len(names) <= 1) and scheduler in (None, "processes"):
        return run_all(out, settings, only=names, progress=progress)
    import dask

    ordered = _order(names)
    keys = {f"validation-case-{len(ordered) - k:03d}-{n}": n for k, n in enumerate(ordered)}
    # the local schedulers start independent tasks in descending order of their keys
    tasks = [dask.delayed(case_task, pure=False)(name, out, settings, dask_key_name=key)
             for key, name in keys.items()]  # fmt: skip
    if progress is not None:
        progress(f"{len(names)} cases on {f'{workers} local' if local else 'the cluster'} workers")
    found: dict[str, CaseResult] = {}
    try:
        if local:
            _local(tasks, keys, found, scheduler or "processes", workers, progress)
        else:
            from raildyn.studies.sweep import _on_cluster

            for name, case in zip(keys.values(), _on_cluster(tasks, scheduler), strict=True):
                found[name] = case
                _say(progress, case)
    except Exception as exc:  # a worker died: the finished cases stay, the rest fail
        for name in names:
            if name not in found:
                found[name] = CaseResult(name, name, error=f"{type(exc).__name__}: {exc}")
    return [found[name] for name in names]


def _local(tasks, keys, found, scheduler: str, workers: int, progress) -> None:
    """Compute on a local scheduler; each case into ``found`` and reported as it ends."""
    import dask
    from dask.callbacks import Callback

    def finished(key, result, dsk, state, worker_id):
        found[keys[key]] = result
        _say(progress, result)

    options = {}
    if scheduler == "processes":
        _warm(progress)
        # one case per submission (dask's default batches six tasks to a worker)
        options = {"num_workers": workers, "chunksize": 1}
    with Callback(posttask=finished):
        dask.compute(*tasks, scheduler=scheduler, **options)
