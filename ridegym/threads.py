"""The thread policy of the compiled kernels (and of BLAS beside them).

A parallel region costs little on a quiet machine, but on a busy one (a hyper-parameter sweep, one
training process per core, ``SubprocVecEnv``, CI beside other jobs) it has to wait until every one of its
threads has been scheduled, so a step that should take microseconds takes an OS time slice. The rules:

* **Serial below a work threshold.** :func:`use_parallel` says whether a kernel call is worth a
  parallel region: only with at least two threads, at least :data:`PARALLEL_MIN_MEMBERS` members per
  thread, and at least :data:`PARALLEL_MIN_WORK` member-RK4-steps in the call (about 1.5 ms of work).
  A single environment, a small vector environment and every observation call run serial.
* **One knob.** :func:`set_num_threads` (or the environment variable ``RIDEGYM_NUM_THREADS``, read at
  the first kernel call) sets the number of threads of the compiled kernels (numba) and of BLAS
  (threadpoolctl) together; :func:`get_num_threads` reads it back.
* **One thread per worker process.** A process started by :mod:`multiprocessing` (process pools,
  gymnasium's ``AsyncVectorEnv``, SB3's ``SubprocVecEnv``, Dask's worker processes) defaults to one
  thread unless ``RIDEGYM_NUM_THREADS`` says otherwise: the pool already uses the cores.

The results do not depend on the number of threads: every member is integrated by the same compiled
code, alone, whichever thread runs it (``tests/ridegym/test_simulation.py`` checks this bit for bit).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable
from typing import Any, TextIO

import numba

if "NUMBA_THREADING_LAYER" not in os.environ:
    # numba's own work queue, not GNU OpenMP: its idle threads sleep instead of spinning (under 4 busy
    # processes a 256-member vector environment kept 0.45 of its quiet speed against 0.3 with OpenMP's
    # spinning threads), and a process that forks after a parallel region (gymnasium's AsyncVectorEnv,
    # SB3's SubprocVecEnv with fork) keeps working (GNU OpenMP aborts the child). It is not thread-safe:
    # :func:`run` gives the parallel kernel to one calling thread at a time, the others run serial.
    numba.config.THREADING_LAYER = "workqueue"  # type: ignore[attr-defined]  # numba sets its config at run time

ENV_VAR = "RIDEGYM_NUM_THREADS"
"""The environment variable that sets the number of threads (a whole number >= 1), read at the first kernel call."""

PARALLEL_MIN_WORK = 2_000
"""Member-RK4-steps a kernel call must hold to run in parallel (about 1.5 ms of work on one core, a step with its
exponential mode costing about 0.8 us: a parallel
region's start and end cost microseconds on a quiet machine, an OS time slice on a busy one)."""

PARALLEL_MIN_MEMBERS = 8
"""Members per thread a kernel call must have to run in parallel (fewer cannot share the work out evenly)."""

_state: dict[str, Any] = {"threads": None}  # None until set: the default is decided on first use


def _default_threads() -> int:
    """``RIDEGYM_NUM_THREADS`` if set; 1 in a process started by multiprocessing; else numba's default (the cores)."""
    raw = os.environ.get(ENV_VAR)
    if raw is not None and raw.strip():
        try:
            n = int(raw)
        except ValueError:
            raise ValueError(f"{ENV_VAR}={raw!r} must be a whole number >= 1") from None
        if n < 1:
            raise ValueError(f"{ENV_VAR}={raw!r} must be a whole number >= 1")
        return n
    if multiprocessing.parent_process() is not None:
        return 1
    return int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]


def set_num_threads(n: int | None = None) -> int:
    """Threads of the compiled kernels and of BLAS in this process: ``n`` (a whole number >= 1, at most the
    cores numba was started with), or None for the default (``RIDEGYM_NUM_THREADS``, 1 in a worker process,
    else one per core). Returns the number set."""
    if n is None:
        n = _default_threads()
    if isinstance(n, bool) or not isinstance(n, int) and not hasattr(n, "__index__"):
        raise ValueError(f"n={n!r} must be a whole number of threads >= 1")
    n = int(n)
    top = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    if not 1 <= n:
        raise ValueError(f"n={n!r} must be a whole number of threads >= 1 (at most {top} here)")
    n = min(n, top)
    numba.set_num_threads(n)
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(n, user_api="blas")
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        pass
    _state["threads"] = n
    return n


def get_num_threads() -> int:
    """The number of threads the compiled kernels use in this process (the default applied on first call)."""
    if _state["threads"] is None:
        set_num_threads(None)
    return int(_state["threads"])


def use_parallel(members: int, member_steps: int) -> bool:
    """Whether a kernel call over ``members`` members and ``member_steps`` member-RK4-steps in all should run in
    a parallel region (see the module's rules)."""
    t = get_num_threads()
    return t > 1 and members >= PARALLEL_MIN_MEMBERS * t and member_steps >= PARALLEL_MIN_WORK


def worker_threads(threads: int = 1) -> None:
    """``threads`` threads for the compiled kernels and BLAS in this worker, and the same share for OpenMP/MKL
    users imported later in it (torch reads these at import): process pools' initializer and Dask's plugin."""
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", ENV_VAR):
        os.environ.setdefault(var, str(max(1, int(threads))))
    set_num_threads(max(1, int(threads)))


def worker_init(threads: int = 1, parent: int | None = None) -> None:
    """Initializer for worker processes: :func:`worker_threads`, and the worker ends with its parent
    (:func:`exit_with_parent`; ``parent``: the pid of the process that started the pool, as it gave it)."""
    worker_threads(threads)
    exit_with_parent(parent=parent)


def exit_with_parent(poll_s: float = 0.5, parent: int | None = None) -> None:
    """End this process within ``poll_s`` s of its parent's death, even in the middle of a task.

    A worker pool's workers otherwise finish the task they hold (minutes of a long simulation) after the parent
    was killed (SIGKILL leaves it no time to stop them). A daemon thread watches the parent's pid; once the
    process has been handed to another parent, it exits at once (``os._exit``: nothing of a dead job to keep).
    ``parent``: the pid the parent had when it started this process (default: the parent now). Give it: a spawned
    worker imports for seconds before its initializer runs, and a parent killed meanwhile would otherwise be
    taken for the new one (init), and the worker would outlive it (seen on a loaded 2-core machine)."""
    parent = os.getppid() if parent is None else int(parent)
    if os.getppid() != parent:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="exit with parent", daemon=True).start()


_parallel_region = threading.Lock()  # one calling thread at a time in a parallel kernel (the work queue's rule)


def compile_notice(kernel_fn: Callable[..., Any], stream: TextIO | None = None) -> bool:
    """Say on ``stream`` (default stderr) that the compiled kernels are being built when numba's cache has no entry
    for ``kernel_fn`` newer than its source (a fresh install or a changed kernel: a minute or two of silence
    otherwise). Returns whether it said so. :func:`run` asks once per process."""
    import sys

    py = getattr(kernel_fn, "py_func", kernel_fn)
    src = py.__code__.co_filename
    cache = os.path.join(os.path.dirname(src), "__pycache__")
    stem = f"{os.path.splitext(os.path.basename(src))[0]}.{py.__name__}-{py.__code__.co_firstlineno}."
    try:
        fresh = any(f.startswith(stem) and f.endswith(".nbi")
                    and os.path.getmtime(os.path.join(cache, f)) >= os.path.getmtime(src)
                    for f in os.listdir(cache))
    except OSError:
        fresh = False
    if not fresh:
        print("ridegym: compiling the simulator's kernels (once after an install or an update: a minute or two; "
              "later runs load them from numba's cache)", file=stream or sys.stderr, flush=True)
    return not fresh


def announce_compile(kernel_fn: Callable[..., Any]) -> None:
    """:func:`compile_notice` once per process, before the first compiled call of any kind (the step-size rule's
    Jacobian compiles the equations before the first step does)."""
    if not _state.get("noticed"):
        _state["noticed"] = True
        compile_notice(kernel_fn)


def run(parallel: Callable[..., Any], serial: Callable[..., Any], members: int, member_steps: int, *args: Any) -> None:
    """Call the compiled ``parallel`` kernel or its ``serial`` twin with ``args``: parallel where
    :func:`use_parallel` says the call pays for it and no other thread of this process is in a parallel
    kernel now (then serial: never a wait, never two parallel regions at once). Both give the same numbers."""
    announce_compile(serial)
    if use_parallel(members, member_steps) and _parallel_region.acquire(blocking=False):
        try:
            parallel(*args)
        finally:
            _parallel_region.release()
    else:
        serial(*args)


__all__ = ["ENV_VAR", "PARALLEL_MIN_WORK", "PARALLEL_MIN_MEMBERS", "set_num_threads", "get_num_threads", "worker_threads",
           "use_parallel", "worker_init", "exit_with_parent", "compile_notice", "announce_compile", "run"]
