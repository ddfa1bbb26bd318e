"""Running the nodes of a study: batches, executors, checkpoints, progress.

Process pools must start their workers with ``spawn`` (or ``forkserver``):
``ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn"))``;
the compiled kernel's OpenMP threads do not survive a ``fork``.

:func:`evaluate` splits the parameter sets of a study into batches, runs each
batch as one call of the (batched) model, in the calling process or on any
``concurrent.futures.Executor`` (a ``ProcessPoolExecutor``, or a Dask cluster's
``Client.get_executor()``), and, with ``checkpoint=PATH``, writes every finished
batch to disk atomically so that an interrupted study resumes where it stopped.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from typing import Any

import numpy as np

from ridegym.files import atomic_write  # the project imports: the shared file utilities and the thread policy
from ridegym.threads import worker_init


def _init_worker(threads: int, parent: int | None = None) -> None:
    worker_init(threads, parent)  # numba, BLAS and the OpenMP/MKL users imported later (torch) share the cores out


def _picklable(obj) -> bool:
    import pickle

    try:
        pickle.dumps(obj)
    except Exception:
        return False
    return True


def local_processes(workers: int | None = None) -> ProcessPoolExecutor:
    """A pool of ``workers`` local processes (default: one per core), started with ``spawn``.

    The cores are shared out: each worker's compiled kernel runs
    ``cores // workers`` threads, so the pool does not oversubscribe the machine.
    """
    import multiprocessing

    cores = os.cpu_count() or 1
    n = cores if workers is None else int(workers)
    if n < 1:
        raise ValueError(f"workers={workers!r} must be >= 1")
    return ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn"), initializer=_init_worker,
                               initargs=(max(1, cores // n), os.getpid()))


def _fingerprint(params: Mapping[str, np.ndarray], model) -> str:
    h = hashlib.sha256()
    h.update(repr(getattr(model, "describe", lambda: type(model).__name__)()).encode())
    for k in sorted(params):
        h.update(k.encode())
        h.update(np.ascontiguousarray(params[k], dtype=float).tobytes())
    return h.hexdigest()[:20]


def _save_atomic(path: str, arrays: dict) -> None:
    atomic_write(path, lambda tmp: np.savez(tmp, **arrays))


def evaluate(model: Callable[[Mapping[str, np.ndarray]], np.ndarray], params: Mapping[str, np.ndarray], *,
             batch_size: int | None = None, executor: Executor | str | None = "local",
             checkpoint: str | None = None,
             progress: bool = False, desc: str = "runs") -> np.ndarray:
    """Model outputs (M,) or (M, k) for every parameter set (arrays of equal length M), batch by batch.

    Results do not depend on the batch size or executor (each member of a batch
    is simulated independently): bit for bit within one process, to rounding
    (about 1e-14 relative) in worker processes that compiled the kernel afresh. With ``checkpoint``, finished batches are
    kept in that ``.npz`` file (written atomically) together with a fingerprint
    of the study; a rerun with the same study skips them, a different study
    refuses the file rather than mixing results.

    ``executor``: ``"local"`` (default) runs a single batch in this process, where
    the compiled kernel already spreads the members over every core, and several
    batches on :func:`local_processes` (one worker per core, at most one per
    batch); ``None`` runs every batch in this process; or any
    ``concurrent.futures.Executor`` (a Dask ``Client.get_executor()``, say).
    The model must then be picklable (``agents.OpenLoop``/``agents.ClosedLoop`` are); with
    ``"local"`` a model that is not runs in this process.
    """
    arrays, M = _as_arrays(params)
    bs = M if batch_size is None else int(batch_size)
    if bs < 1:
        raise ValueError(f"batch_size={batch_size!r} must be >= 1")
    res = _Results(M, bs, _fingerprint(arrays, model), checkpoint)
    todo = [i for i in range(len(res.starts)) if not res.done[i]]

    def chunk(i: int) -> dict[str, np.ndarray]:
        s = res.starts[i]
        return {k: v[s:s + bs] for k, v in arrays.items()}

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=M, desc=desc, initial=res.finished_runs(), leave=False)
    executor, own = _executor(executor, len(todo), model)
    ok = False
    try:
        if executor is None:
            for i in todo:
                res.store(i, model(chunk(i)))
                if bar is not None:
                    bar.update(res.size(i))
        else:
            futures = {executor.submit(model, chunk(i)): i for i in todo}
            for fut in as_completed(futures):
                res.store(futures[fut], fut.result())
                if bar is not None:
                    bar.update(res.size(futures[fut]))
        ok = True
    finally:
        if own is not None:
            if ok:
                own.shutdown(wait=True)
            else:  # interrupted or failed: what finished is in the checkpoint; the workers stop now
                stop_processes(own)
        if bar is not None:
            bar.close()
    assert res.values is not None  # every batch stored
    return res.values


def _as_arrays(params: Mapping[str, np.ndarray]) -> tuple[dict[str, np.ndarray], int]:
    names = list(params)
    if not names:
        raise ValueError("no parameters to evaluate")
    arrays = {k: np.atleast_1d(np.asarray(params[k], float)) for k in names}
    M = len(arrays[names[0]])
    if any(len(v) != M for v in arrays.values()):
        raise ValueError("parameter arrays of a study must have equal lengths")
    return arrays, M


def _executor(executor, n_batches: int, model) -> tuple[Executor | None, Executor | None]:
    """The executor to use and the one this study owns (and must shut down), from ``evaluate``'s argument."""
    if not isinstance(executor, str):
        return executor, None
    if executor != "local":
        raise ValueError(f"executor={executor!r}: give 'local', None or a concurrent.futures.Executor")
    if n_batches > 1 and (os.cpu_count() or 1) > 1 and _picklable(model):
        own = local_processes(min(os.cpu_count() or 1, n_batches))
        return own, own
    return None, None


class _Results:
    """The outputs of a study's batches, kept in an atomic checkpoint file if one is named."""

    def __init__(self, M: int, batch_size: int, fingerprint: str, checkpoint: str | None):
        self.M, self.bs, self.fp, self.checkpoint = M, batch_size, fingerprint, checkpoint
        self.starts = list(range(0, M, batch_size))
        self.values = None  # (M,) or (M, k) after the first batch
        self.done = np.zeros(len(self.starts), bool)
        if checkpoint and os.path.exists(checkpoint):
            try:
                with np.load(checkpoint, allow_pickle=False) as z:
                    meta = json.loads(str(z["meta"]))
                    values, done = np.array(z["values"]), np.array(z["done"])
            except Exception as e:  # truncated, empty, not an npz, missing keys
                raise ValueError(f"checkpoint {checkpoint} is damaged ({type(e).__name__}: {e}); remove it to "
                                 f"start the study again") from None
            if meta.get("fingerprint") != fingerprint or meta.get("batch_size") != batch_size:
                raise ValueError(f"checkpoint {checkpoint} belongs to a different study "
                                 f"(or batch size); remove it or choose another path")
            if "checksum" not in meta:
                raise ValueError(f"checkpoint {checkpoint} was written by an older ridegym (it has no checksum); "
                                 f"remove it to start the study again")
            if meta.get("checksum") != _checksum(values, done) or done.shape != self.done.shape \
                    or values.shape[0] != M:
                raise ValueError(f"checkpoint {checkpoint} does not match its checksum (changed after it was "
                                 f"written, or damaged); remove it to start the study again")
            self.values, self.done[:] = values, done

    def size(self, i: int) -> int:
        return min(self.bs, self.M - self.starts[i])

    def finished_runs(self) -> int:
        return int(sum(self.size(i) for i in range(len(self.starts)) if self.done[i]))

    def store(self, i: int, values) -> None:
        values = np.asarray(values, float)
        if self.values is None:
            self.values = np.full((self.M,) + values.shape[1:], np.nan)
        self.values[self.starts[i]:self.starts[i] + self.bs] = values
        self.done[i] = True
        if self.checkpoint:
            meta = np.array(json.dumps({"fingerprint": self.fp, "batch_size": self.bs,
                                        "checksum": _checksum(self.values, self.done)}))
            _save_atomic(self.checkpoint, {"values": self.values, "done": self.done, "meta": meta})


def _checksum(values: np.ndarray, done: np.ndarray) -> str:
    """SHA-256 of a checkpoint's arrays: a value changed by hand or by a damaged disk is noticed."""
    h = hashlib.sha256()
    for a in (np.ascontiguousarray(values, float), np.ascontiguousarray(done, bool)):
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def dask_executor(scheduler: str, *, timeout_s: float = 30.0) -> tuple[Executor, Callable[[], None]]:
    """The executor of the Dask cluster whose scheduler listens at ``scheduler`` (``tcp://host:8786``), and the
    function that disconnects from it.

    Every worker of the cluster, also one that joins later, runs the compiled kernels serially and BLAS on one
    thread while connected (a worker plugin, removed on disconnect). The kernels hold the GIL, so a worker
    runs one simulation at a time: start the workers as ``dask worker ADDRESS --nworkers N --nthreads 1``.
    The tasks' files (policy folders, a benchmark's seed runs) are read and written at the paths the client
    gives: the workers must share that file system (give absolute paths). On disconnect, tasks not yet started
    are dropped; tasks already running finish on their workers. Needs ``distributed`` (``pip install
    'ridegym[cluster]'``); an address that does not answer within ``timeout_s`` seconds raises OSError."""
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise ValueError(f"scheduler={scheduler!r}: expected a Dask scheduler address, e.g. tcp://127.0.0.1:8786")
    try:
        from distributed import Client, WorkerPlugin
    except ImportError:
        raise ValueError("a Dask cluster needs the 'distributed' package: pip install 'ridegym[cluster]'") from None

    class KernelThreads(WorkerPlugin):  # pickled by value (cloudpickle): nothing of this module is needed there
        name = "ridegym-kernel-threads"

        def setup(self, worker: Any) -> None:  # distributed's Worker
            from ridegym.threads import worker_threads

            worker_threads(1)  # process-wide: every kernel call of the worker's tasks runs serially

    try:
        client = Client(scheduler.strip(), timeout=float(timeout_s))
    except (OSError, TimeoutError) as e:
        raise OSError(f"no Dask scheduler answered at {scheduler!r} within {timeout_s:g} s ({e})") from None
    try:
        client.register_plugin(KernelThreads())
    except Exception as e:  # e.g. a worker without ridegym installed
        client.close()
        raise OSError(f"the Dask cluster at {scheduler!r} could not prepare its workers: {type(e).__name__}: "
                      f"{e} (is ridegym installed on every worker?)") from None

    def disconnect() -> None:
        try:
            client.unregister_worker_plugin(KernelThreads.name)
        except Exception:  # noqa: BLE001 - the cluster may be gone already; disconnecting still must work
            pass
        client.close()

    return client.get_executor(), disconnect


def stop_processes(executor: Executor) -> None:
    """Stop a process pool now (on Ctrl-C, SIGTERM or an error): its workers are killed, not awaited."""
    stop = getattr(executor, "terminate_workers", None)  # Python >= 3.14
    if stop is not None:
        stop()
        return
    for proc in list(getattr(executor, "_processes", {}).values()):  # ProcessPoolExecutor's workers
        if proc.is_alive():
            proc.terminate()
    executor.shutdown(wait=False, cancel_futures=True)


__all__ = ["local_processes", "dask_executor", "evaluate", "stop_processes"]
