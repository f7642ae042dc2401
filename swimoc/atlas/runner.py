"""Running a sweep: resumable, in local worker processes or on a Dask cluster.

:func:`run_sweep` (1) opens the journal next to the output (refusing a
journal or an output of a different definition), (2) submits the chunks not
journaled yet to the backend, (3) journals each finished chunk as it
arrives, (4) assembles the netCDF atomically at the end (also when
interrupted, as a partial atlas).  Backends:

* ``workers >= 1`` (default: all cores): a ``ProcessPoolExecutor`` with the
  ``forkserver`` start method; workers build their own CasADi models, nothing
  CasADi is pickled.  Worker stdout/stderr (C-level solver output included)
  go to the log file next to the output.
* ``workers == 0``: in this process (debugging, profiling).
* ``scheduler = "tcp://host:port"``: the same point function
  (:func:`swimoc.atlas.evaluate.evaluate_chunk`) on an existing Dask
  distributed cluster.

Progress is one tqdm bar over points on stderr.
"""

from __future__ import annotations

import datetime as _dt
import multiprocessing
import os
import signal
import sys
import time
import uuid
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from swimoc.atlas.definition import SweepDefinition
from swimoc.atlas.evaluate import STATUS_CODES, evaluate_chunk
from swimoc.atlas.journal import DefinitionMismatch, Journal, log_path

__all__ = ["RunOptions", "RunSummary", "run_sweep", "assemble_output"]

_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS",
                "NUMEXPR_NUM_THREADS")


@dataclass(frozen=True)
class RunOptions:
    """How to run a sweep (none of this enters the definition hash).

    Attributes
    ----------
    workers : int or None
        Local worker processes; ``None``: ``os.cpu_count()``; ``0``: in process.
    scheduler : str or None
        Address of a Dask distributed scheduler; overrides ``workers``.
    progress : bool
        Show the tqdm progress bar on stderr.
    keep_journal : bool
        Keep the journal after a complete run (it is deleted by default; the
        netCDF then is the checkpoint).
    verbose_log : bool
        Log one line per point (default: only failures, warnings, chunk summaries).
    throttle : float
        Seconds each chunk sleeps after its work (testing aid, default 0).
    max_in_flight : int or None
        Chunks submitted ahead (default ``4 * workers``).
    force : bool
        Run even if the estimated memory, time or disk use is above the
        limits of :mod:`swimoc.atlas.budget` (default: refuse before allocating).
    """

    workers: int | None = None
    scheduler: str | None = None
    progress: bool = True
    keep_journal: bool = False
    verbose_log: bool = False
    throttle: float = 0.0
    max_in_flight: int | None = None
    force: bool = False

    def __post_init__(self) -> None:
        if self.workers is not None and (isinstance(self.workers, bool) or int(self.workers) != self.workers
                                         or self.workers < 0):
            raise ValueError(f"workers must be a non-negative integer, got {self.workers!r}")
        if self.throttle < 0:
            raise ValueError(f"throttle must be >= 0, got {self.throttle!r}")
        if self.max_in_flight is not None and self.max_in_flight < 1:
            raise ValueError(f"max_in_flight must be >= 1, got {self.max_in_flight!r}")


@dataclass(frozen=True)
class RunSummary:
    """What a call of :func:`run_sweep` did.

    Attributes
    ----------
    out : Path
        The netCDF written (complete or partial).
    run_id : str
        Identifier of this run (stored in the chunks it computed).
    points, chunks : int
        Totals of the sweep.
    chunks_before : int
        Chunks already journaled when the run started (not recomputed).
    chunks_computed : int
        Chunks computed by this run.
    points_failed : int
        Points whose status is not ``ok`` (whole sweep, after this run).
    points_pending : int
        Points still to compute (0 when complete).
    interrupted : bool
        True if the run was stopped (Ctrl-C / SIGTERM) before the end.
    wall_s : float
        Wall time of this run.
    backend : str
    """

    out: Path
    run_id: str
    points: int
    chunks: int
    chunks_before: int
    chunks_computed: int
    points_failed: int
    points_pending: int
    interrupted: bool
    wall_s: float
    backend: str

    @property
    def complete(self) -> bool:
        """True if every point has been computed (successfully or not)."""
        return self.points_pending == 0


@contextmanager
def _single_threaded_env() -> Iterator[None]:
    """One BLAS/OpenMP thread per worker process (the pool provides the parallelism)."""
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    for k in _THREAD_VARS:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _watch_coordinator(pid: int, interval: float = 0.5) -> None:
    """Exit this worker when the coordinating process is gone (e.g. killed by SIGKILL).

    Pool workers hold both ends of their task queue, so they would otherwise
    wait forever for work from a dead coordinator.
    """
    while True:
        time.sleep(interval)
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            os._exit(3)
        except PermissionError:  # pragma: no cover - pid reused by another user's process
            os._exit(3)


def _worker_init(log_file: str, coordinator: int) -> None:
    """Local worker start-up: solver output to the log, Ctrl-C handled by the coordinator only,
    exit when the coordinator dies."""
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_coordinator, args=(coordinator,), daemon=True, name="watch-coordinator").start()
    try:
        fd = os.open(log_file, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
    except OSError:
        pass


def evaluate_for_journal(task: dict) -> dict:
    """:func:`~swimoc.atlas.evaluate.evaluate_chunk`, plus the chunk file's text when the task has ``journal``
    (``{"hash", "run_id"}``): the JSON encoding is done by the worker, not by the coordinator."""
    rec = evaluate_chunk(task)
    j = task.get("journal")
    if j:
        rec["journal_text"] = Journal.encode(rec, j["hash"], j["run_id"])
    return rec


def _local_results(tasks: Sequence[dict], workers: int, log_file: Path, max_in_flight: int) -> Iterator[dict]:
    ctx = multiprocessing.get_context("forkserver")
    try:
        ctx.set_forkserver_preload(["swimoc.atlas.evaluate", "numpy", "casadi"])
    except (AttributeError, ValueError):
        pass
    with _single_threaded_env():
        ex = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init,
                                 initargs=(str(log_file), os.getpid()))
    pending = list(reversed(tasks))
    running: set = set()
    clean = False
    try:
        while pending or running:
            while pending and len(running) < max_in_flight:
                running.add(ex.submit(evaluate_for_journal, pending.pop()))
            done, running = wait(running, return_when=FIRST_COMPLETED)
            for f in done:
                yield f.result()
        clean = True
    finally:
        for f in running:
            f.cancel()
        if clean:
            ex.shutdown(wait=True)
        else:
            procs = list(getattr(ex, "_processes", {}).values())  # our own workers: end them by id
            ex.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                try:
                    if p.is_alive():
                        p.terminate()
                except (OSError, ValueError, AttributeError):
                    pass
            for p in procs:
                try:
                    p.join(timeout=5)
                except (OSError, ValueError, AttributeError, AssertionError):
                    pass


def _serial_results(tasks: Sequence[dict]) -> Iterator[dict]:
    for t in tasks:
        yield evaluate_chunk(t)


def _dask_results(tasks: Sequence[dict], address: str, max_in_flight: int) -> Iterator[dict]:
    from distributed import Client, as_completed

    client = Client(address, timeout="30s", set_as_default=False)
    futures: list = []
    try:
        pending = list(reversed(tasks))
        while pending and len(futures) < max_in_flight:
            futures.append(client.submit(evaluate_chunk, pending.pop(), pure=False))
        ac = as_completed(list(futures), loop=client.loop)
        for f in ac:
            futures.remove(f)
            yield f.result()
            if pending:
                g = client.submit(evaluate_chunk, pending.pop(), pure=False)
                futures.append(g)
                ac.add(g)
    finally:
        if futures:
            try:
                client.cancel(futures)
            except Exception:  # noqa: BLE001 - best effort on shutdown
                pass
        client.close()


def _check_output(defn: SweepDefinition, out: Path):
    """The stored atlas at ``out`` (or None); DefinitionMismatch if it is another definition."""
    from swimoc.atlas.store import open_atlas

    if not out.exists():
        return None
    ds = open_atlas(out)
    stored = ds.attrs.get("definition_hash")
    if stored != defn.hash:
        raise DefinitionMismatch(
            f"{out} holds an atlas of a different sweep definition (hash {str(stored)[:12]}..., this definition "
            f"{defn.hash[:12]}...); refusing to overwrite or mix. Use another --out, or delete {out}.")
    return ds


def assemble_output(defn: SweepDefinition, out: str | Path, journal: Journal | None = None, *,
                    dataset: bool = True):
    """Assemble the journal of ``out`` into the netCDF ``out`` (atomically); returns the dataset.

    With ``dataset=False`` the atlas is assembled and written as plain arrays
    (:class:`~swimoc.atlas.ncwrite.PlainAtlas`, the same file, no xarray import)
    and that is returned.
    """
    from swimoc.atlas.store import assemble_plain, write_atlas

    out = Path(out)
    journal = journal or Journal(out)
    plain = assemble_plain(defn, journal.records(defn.hash))
    write_atlas(plain, out)
    return plain.to_dataset() if dataset else plain


def _backend_name(options: RunOptions, workers: int) -> str:
    if options.scheduler:
        return f"dask({options.scheduler})"
    return "in-process" if workers == 0 else f"local({workers} processes)"


def run_sweep(defn: SweepDefinition, out: str | Path, options: RunOptions | None = None) -> RunSummary:
    """Run (or resume) a sweep and write its atlas to ``out`` (netCDF).

    Parameters
    ----------
    defn : SweepDefinition
    out : str or Path
        Output ``.nc``; the journal (``NAME.journal/``) and the log
        (``NAME.log``) live next to it.
    options : RunOptions, optional

    Returns
    -------
    RunSummary

    Raises
    ------
    DefinitionMismatch
        If ``out`` or its journal holds results of another definition.
    SweepLocked
        If another process is running the same output.
    ValueError
        If an evaluator is unavailable (e.g. ``optimal`` without :mod:`swimoc.ocp`).
    swimoc.atlas.budget.BudgetExceeded
        If the sweep's estimated resources are above the limits (unless ``options.force``).
    """
    from tqdm import tqdm

    from swimoc.atlas.store import AtlasArrays, open_atlas, seed_journal, write_atlas

    options = options or RunOptions()
    t_start = time.perf_counter()
    out = Path(out)
    if out.suffix != ".nc":
        raise ValueError(f"out must be a .nc path, got {str(out)!r}")
    if "optimal" in defn.evaluators:
        from swimoc.atlas.optimal import check_available

        check_available(defn)
    workers = options.workers if options.workers is not None else (os.cpu_count() or 1)
    from swimoc.atlas.budget import check as check_budget

    check_budget(defn, workers, force=options.force)  # refuse a sweep above the limits before allocating
    backend = _backend_name(options, workers)
    run_id = f"{_dt.datetime.now(_dt.timezone.utc).strftime('%Y%m%dT%H%M%SZ')}-{uuid.uuid4().hex[:8]}"
    out.parent.mkdir(parents=True, exist_ok=True)
    journal = Journal(out)
    log_file = log_path(out)
    interrupted = False
    computed = 0
    with journal.locked():
        stored = _check_output(defn, out)
        had_journal = journal.exists()
        journal.open(defn)
        if not had_journal and stored is not None:
            seed_journal(defn, stored, journal)
        chunks = defn.chunks()
        done = journal.done_chunks()
        todo = [(cid, c) for cid, c in enumerate(chunks) if cid not in done]
        done_points = sum(len(chunks[c]) for c in done if c < len(chunks))
        d = defn.to_dict()
        tasks = [{"definition": d, "chunk": cid, "indices": list(c), "throttle": options.throttle,
                  "verbose": options.verbose_log, "journal": {"hash": defn.hash, "run_id": run_id}}
                 for cid, c in todo]
        arrays = AtlasArrays(defn)  # filled as the chunks arrive
        with open(log_file, "a", buffering=1) as log:
            log.write(f"=== {defn.name} run {run_id} pid {os.getpid()} {backend}: {len(todo)} of {len(chunks)} "
                      f"chunks to compute ({defn.n_points - done_points} of {defn.n_points} points); "
                      f"hash {defn.hash[:12]}\n")
            failed_here = 0
            if tasks:
                n_flight = options.max_in_flight or max(2, 4 * max(workers, 1))
                if options.scheduler:
                    results = _dask_results(tasks, options.scheduler, n_flight)
                elif workers == 0:
                    results = _serial_results(tasks)
                else:
                    results = _local_results(tasks, workers, log_file, n_flight)
                bar = tqdm(total=defn.n_points, initial=done_points, unit="pt", desc=defn.name, file=sys.stderr,
                           disable=not options.progress, dynamic_ncols=True, mininterval=0.5, smoothing=0.05)
                try:
                    for rec in results:
                        journal.write(rec, defn.hash, run_id)
                        arrays.add(rec)
                        computed += 1
                        sts = np.array([st for st in rec["status"].values()], dtype=np.int64).reshape(
                            -1, len(rec["indices"]))
                        n_bad = int(np.count_nonzero(np.any(sts != STATUS_CODES["ok"], axis=0)))
                        failed_here += n_bad
                        log.write(f"chunk {rec['chunk']}: {len(rec['indices'])} points, {n_bad} not ok, "
                                  f"{rec['wall_s']:.3f} s (pid {rec['pid']} on {rec['host']})\n")
                        for line in rec["log"]:
                            log.write(line.rstrip("\n") + "\n")
                        bar.update(len(rec["indices"]))
                        if failed_here:
                            bar.set_postfix(failed=failed_here, refresh=False)
                except KeyboardInterrupt:
                    interrupted = True
                    log.write(f"run {run_id} interrupted after {computed} chunks\n")
                finally:
                    close = getattr(results, "close", None)
                    if close is not None:
                        close()
                    bar.close()
        ds = None
        if computed or stored is None or had_journal:  # this run's chunks are in arrays already
            for rec in journal.records(defn.hash, chunks=sorted(done)):
                arrays.add(rec)
            ds = arrays.plain()
            write_atlas(ds, out)  # (the counts below are attributes)
        else:
            ds = stored
        if ds is None:
            ds = open_atlas(out)
        pending = int(ds.attrs["points_pending"])
        failed = int(ds.attrs["points_failed"])
        if pending == 0 and not options.keep_journal:
            journal.remove()
    with open(log_file, "a") as log:
        log.write(f"=== run {run_id} {'interrupted' if interrupted else 'finished'}: {computed} chunks computed, "
                  f"{pending} points pending, {failed} points not ok, {time.perf_counter() - t_start:.2f} s\n")
    return RunSummary(out=out, run_id=run_id, points=defn.n_points, chunks=len(chunks), chunks_before=len(done),
                      chunks_computed=computed, points_failed=failed, points_pending=pending,
                      interrupted=interrupted, wall_s=time.perf_counter() - t_start, backend=backend)
