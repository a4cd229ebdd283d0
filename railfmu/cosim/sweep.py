"""Sweeps: one run per grid point, persisted as it finishes, resumable, on a local
process pool or a Dask distributed cluster.

Each run writes ``runs/<id>.json`` (its summary and metrics) and ``runs/<id>.csv``
(its time histories) atomically, so an interrupted sweep never leaves a half
result behind; ``resume=True`` skips every point whose summary is there with
the same grid values. Results do not depend on the executor: a run is a pure
function of the scenario and its point.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import sys
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from ..errors import RailFmuError, ScenarioError
from .master import StopFlag, signal_name, stop_on_signals
from .scenario import BUILTIN_FMUS, Scenario, is_file_key, parse_scenario


@dataclass(frozen=True)
class Job:
    """Everything a worker needs for one run; picklable and free of open resources."""
    run_id: str
    point: dict[str, float]
    overrides: dict[str, float]
    raw: dict
    path: str | None
    out_dir: str
    fmu_dir: str | None


def point_overrides(sc: Scenario, point: dict[str, float]) -> dict[str, float]:
    out: dict[str, float] = {}
    for a in sc.sweep:
        for t in a.targets:
            out[t] = point[a.name]
    return out


class Jobs(Sequence):
    """The jobs of a sweep, one per grid point, made on demand (a grid of a million points starts at once)."""

    def __init__(self, sc: Scenario, out_dir: Path, reduced: bool, fmu_dir: Path | None):
        self.sc, self.points = sc, sc.grid(reduced)
        self._width = max(4, len(str(len(self.points))))
        self._raw = dict(sc.raw)
        self._path = str(sc.path.resolve()) if sc.path else None
        self._out, self._fmu_dir = str(out_dir), str(fmu_dir) if fmu_dir else None

    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        p = self.points[i]
        i = i + len(self) if i < 0 else i
        return Job(f"run_{i:0{self._width}d}", p, point_overrides(self.sc, p), self._raw, self._path, self._out,
                   self._fmu_dir)


def jobs_for(sc: Scenario, out_dir: Path, reduced: bool = False, fmu_dir: Path | None = None) -> Jobs:
    return Jobs(sc, out_dir, reduced, fmu_dir)


#: Most runs a sweep may have: its summaries (a few kB each) are held in memory and written to sweep.json.
MAX_RUNS = 1_000_000


def _fmu_file(job: Job, ref: str) -> Path:
    """The file of FMU ``ref`` of ``job``'s scenario: a built-in one in the FMU folder (not built when
    missing), another by its path, relative to the scenario file."""
    from .master import locate_fmu
    if ref in BUILTIN_FMUS:
        return locate_fmu(ref, Path(job.fmu_dir) if job.fmu_dir else None, build_missing=False)
    return Path(job.path).parent / ref if job.path and not Path(ref).is_absolute() else Path(ref)


def fingerprint(job: Job, sc: Scenario | None = None) -> str:
    """SHA-256 of what a run depends on besides its grid point: the scenario's data, the FMU files and the
    content of every data file a parameter names (:func:`~railfmu.cosim.scenario.is_file_key`: ``record_file``,
    ``record_file_z``, ``layout_file``, ...), resolved as the run resolves it (``~``, the scenario's folder).
    ``sc``: ``job``'s scenario, if parsed already."""
    import hashlib
    sc = sc if sc is not None else parse_scenario(job.raw, Path(job.path) if job.path else None)
    h = hashlib.sha256(json.dumps(job.raw, sort_keys=True, default=str).encode())
    for spec in sorted(job.raw.get("fmus", {}).values(), key=lambda f: str(f.get("fmu"))):
        try:
            p = _fmu_file(job, str(spec.get("fmu")))
        except RailFmuError:     # not built: nothing to hash (a run would refuse to start)
            continue
        if p.exists():
            h.update(hashlib.sha256(p.read_bytes()).digest())
    for f in sorted(sc.fmus, key=lambda f: f.instance):
        for k, v in sorted(f.parameters.items()):
            if is_file_key(k) and isinstance(v, str) and v and Path(v).is_file():
                h.update(f"{f.instance}.{k}".encode() + hashlib.sha256(Path(v).read_bytes()).digest())
    return h.hexdigest()


def run_job(job: Job, should_stop: Callable[[], bool] | None = None, unpacked=None) -> dict:
    """Run one grid point and persist it; returns its summary. Top-level so that pools can pickle it.
    ``unpacked``: the :class:`~railfmu.cosim.master.Unpacked` FMUs of this process's earlier runs."""
    from .master import run_scenario
    from .results import summary, write_csv, write_json

    sc = parse_scenario(job.raw, Path(job.path) if job.path else None)
    runs = Path(job.out_dir) / "runs"
    r = run_scenario(sc, overrides=job.overrides, fmu_dir=Path(job.fmu_dir) if job.fmu_dir else None,
                     should_stop=should_stop, unpacked=unpacked)
    s = summary(sc, r, job.point)
    s["run_id"] = job.run_id
    s["fingerprint"] = fingerprint(job, sc)
    try:     # the time histories first: a summary on disk means the run is complete (--resume skips it)
        write_csv(r, runs / f"{job.run_id}.csv")
        write_json(s, runs / f"{job.run_id}.json")
    except OSError as e:    # the summary still reaches sweep.json; --resume runs the point again
        s["persisted"] = False
        s["write_error"] = f"{e.filename}: {e.strerror}"
    return s


def finished(job: Job, fp: str | None = None) -> dict | None:
    """The persisted summary of ``job`` if it finished with the same grid point, else None (``fp``: the
    :func:`fingerprint` of ``job``, the same for every run of a sweep, if computed already)."""
    p = Path(job.out_dir) / "runs" / f"{job.run_id}.json"
    if not p.exists():
        return None
    try:
        s = json.loads(p.read_text())
    except json.JSONDecodeError:
        return None
    if s.get("point") != job.point:
        raise ScenarioError(f"{p}: was computed for grid point {s.get('point')} but this sweep has {job.point} "
                            f"there; use a fresh --out directory or drop --resume")
    if s.get("fingerprint") != (fp or fingerprint(job)):
        raise ScenarioError(f"{p}: was computed from another version of the scenario or of its FMUs or data files; use a "
                            f"fresh --out directory or drop --resume")
    return s


#: Modules the local workers import before their first run (numpy, numba and fmpy: about half a second). What
#: else the FMUs need (their slave modules, the kernels, scipy where a model uses it) the preload loads.
WORKER_PRELOAD = ("numpy", "fmpy", "fmpy.fmi2", "numba",
                  "railfmu.cosim.master", "railfmu.cosim.results", "railfmu.cosim.sweep")


def _pool_context():
    """Workers forked from a server that has the heavy modules imported already (Linux, macOS); elsewhere spawn.

    Forking the sweep's own process is avoided: it may hold threads (the progress bar) and loaded FMUs.
    """
    import multiprocessing as mp
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(list(WORKER_PRELOAD) + ["railfmu.cosim._preload"])
        return ctx
    return mp.get_context("spawn")


class SweepInterrupted(RailFmuError):
    """A sweep stopped by a signal. ``summaries``: the runs that finished (all persisted), in grid order;
    ``signum``: the signal."""

    def __init__(self, message: str, summaries: list[dict], signum: int):
        super().__init__(message)
        self.summaries, self.signum = summaries, signum


@contextmanager
def sweep_lock(out_dir: Path):
    """Hold ``<out_dir>/.sweep.lock`` for the sweep; a second sweep into the same folder is refused.

    The lock is the operating system's (``flock``), so it goes away with the process that held it, however
    that process ended: a killed sweep never leaves a stale lock behind.
    """
    path = out_dir / ".sweep.lock"
    fh = open(path, "a+")
    try:
        try:
            _lock_file(fh)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "unknown"
            raise ScenarioError(f"{out_dir}: another sweep (process {holder}) is writing into this folder; wait "
                                f"for it to finish, stop it, or give another --out") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        yield
    finally:
        fh.close()


def _lock_file(fh) -> None:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        import msvcrt
        msvcrt.locking(fh.fileno(), msvcrt.LK_NBLCK, 1)
        return
    fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)


def failed_summary(sc: Scenario, job: Job, message: str) -> dict:
    """The summary of a run that ended without a result of its own (a dead worker, a refused start)."""
    return {"scenario": sc.name, "run_id": job.run_id, "status": "failed", "message": message, "failed_at": None,
            "t_end_reached": None, "point": job.point, "metrics": {m.name: None for m in sc.metrics},
            "metric_units": {}, "persisted": False}


def _run_one(job: Job, stop: StopFlag, unpacked) -> tuple[str, Any]:
    """One run in a worker: ``("ok", summary)`` or ``("error", why it has none)``."""
    from .master import Interrupted
    try:
        return "ok", run_job(job, should_stop=stop, unpacked=unpacked)
    except Interrupted:
        return "error", "stopped by SIGTERM before the run finished; nothing of it was kept"
    except RailFmuError as e:
        return "error", str(e)
    except Exception as e:  # a bug: keep its type and text for the sweep's summary
        return "error", f"{type(e).__name__}: {e}"


def _worker_loop(conn) -> None:
    """A worker that lives for many runs: it runs the jobs that come through ``conn`` one after another (each
    run with FMU instances of its own, as :func:`run_job` makes them, from FMUs the worker unpacks once) and
    sends back each run's message. It ends on None, on a closed pipe, after a run that SIGTERM stopped, or at
    once on a SIGTERM between runs; its unpacked FMUs go with it (after a SIGKILL, with the next railfmu
    process's temporary folder, :func:`~railfmu.cosim.master.own_temp_dir`)."""
    from .master import Unpacked
    signal.signal(signal.SIGINT, signal.SIG_IGN)    # Ctrl-C reaches the whole process group: the parent decides
    stop = StopFlag()      # the parent's SIGTERM ends the run at its next step, so its temporary files go too
    busy = [False]
    unpacked = Unpacked()

    def on_term(signum, frame):
        stop.signum = signum
        if not busy[0]:
            unpacked.close()
            os._exit(0)    # waiting for a job: nothing else to end cleanly
    signal.signal(signal.SIGTERM, on_term)
    try:
        while stop.signum is None:
            try:
                job = conn.recv()
            except (EOFError, OSError):
                return
            if job is None:
                return
            busy[0] = True
            msg = _run_one(job, stop, unpacked)
            busy[0] = False
            try:
                conn.send(msg)
            except (BrokenPipeError, OSError):
                return
        conn.close()
    finally:
        unpacked.close()


def _run_local_pool(todo: Iterable[Job], ctx, workers: int, stop: StopFlag, got: Callable[[dict], None],
                    failed: Callable[[Job, str], None],
                    stamp_before: Callable[[str], tuple | None] = lambda run_id: None) -> None:
    """At most ``workers`` runs at once, in worker processes of ``ctx`` (:func:`_worker_server`) that live for
    many runs.

    A worker gets its next job as soon as it has sent the last one's result, so the fork and the warm-up of a
    process (page faults after the fork, first calls) are paid once per worker, not per run. A worker that dies
    (killed, out of memory, a crash in native code) fails only the run it had, and another worker takes its
    place for the jobs left.
    """
    from multiprocessing.connection import wait

    pending = iter(todo)
    more = True
    pool: dict[Any, dict] = {}     # process sentinel -> {proc, conn, job (None: idle)}

    def start_worker() -> dict | None:
        here, there = ctx.Pipe(duplex=True)
        proc = ctx.Process(target=_worker_loop, args=(there,), name="railfmu-sweep-worker")
        try:
            proc.start()
        except (EOFError, OSError):
            here.close()
            there.close()
            if stop():     # the signal reached the server while it was starting: a stop, not a fault
                return None
            raise
        there.close()
        st = pool[proc.sentinel] = {"proc": proc, "conn": here, "job": None}
        return st

    def report(job: Job, msg) -> None:
        if msg[0] == "ok":
            got(msg[1])
        else:
            failed(job, msg[1])

    try:
        while True:
            if stop():
                return
            idle = [st for st in pool.values() if st["job"] is None]
            while more and (idle or len(pool) < workers):
                job = next(pending, None)
                if job is None:
                    more = False
                    break
                st = idle.pop() if idle else start_worker()
                if st is None:
                    return
                st["job"] = job
                try:
                    st["conn"].send(job)
                except (BrokenPipeError, OSError):
                    pass           # the worker is dead: its sentinel reports it below, with this job
            if not more and all(st["job"] is None for st in pool.values()):
                break
            conns = {st["conn"]: key for key, st in pool.items() if st["job"] is not None}
            for obj in wait(list(pool) + list(conns), timeout=0.2):
                if obj in conns:
                    st = pool[conns[obj]]
                    try:
                        msg = obj.recv()
                    except (EOFError, OSError):
                        continue   # it died: its sentinel says so
                    job, st["job"] = st["job"], None
                    report(job, msg)
            for key in [k for k, st in pool.items() if not st["proc"].is_alive()]:
                st = pool.pop(key)
                st["proc"].join()
                job = st["job"]
                if job is not None:
                    try:
                        msg = st["conn"].recv() if st["conn"].poll() else None
                    except (EOFError, OSError):
                        msg = None
                    if msg is not None:
                        report(job, msg)
                    elif (kept := _persisted(job, stamp_before(job.run_id))) is not None:
                        got(kept)        # the worker died after it had written its run: nothing was lost
                    else:
                        code = st["proc"].exitcode
                        how = f"killed by {signal_name(-code)}" if code is not None and code < 0 else \
                            f"exit status {code}"
                        failed(job, f"the worker process running it died ({how}) before the run finished; "
                                    f"nothing of it was kept; --resume runs it again")
                st["conn"].close()
        for st in pool.values():
            try:
                st["conn"].send(None)
            except (BrokenPipeError, OSError):
                pass
        for st in pool.values():
            st["proc"].join(5.0)
    finally:
        _end_processes([st["proc"] for st in pool.values()])
        for st in pool.values():
            st["conn"].close()
            if st["job"] is not None:
                _drop_partial(st["job"], st["proc"].pid)


@contextmanager
def _worker_server(first: Job):
    """The multiprocessing context of a local sweep's workers, its forkserver started at once: the server's
    imports and preload (about a second) then go on while the sweep checks the scenario, takes its lock and
    reads what ``--resume`` keeps. On exit the server is ended and its preload folder removed."""
    ctx = _pool_context()
    preload_dir = None
    try:
        preload_dir = _announce_preload(first)
        if ctx.get_start_method() == "forkserver":
            from multiprocessing import forkserver
            forkserver.ensure_running()      # starts the server and returns; the first fork waits for its preload
        yield ctx
    finally:
        _stop_forkserver()
        os.environ.pop(_PRELOAD_ENV, None)
        if preload_dir is not None:
            shutil.rmtree(preload_dir, ignore_errors=True)


_PRELOAD_ENV = "RAILFMU_SWEEP_PRELOAD"   # railfmu.cosim._preload.ENV (not imported: importing it preloads)


def _announce_preload(job: Job) -> Path | None:
    """Name the sweep's FMUs and a fresh extraction folder for the forkserver's preload
    (:mod:`railfmu.cosim._preload`): every worker then starts with their code and kernels loaded.
    Returns the folder (removed by the caller after the sweep), or None if there is nothing to preload."""
    fmus = _sweep_fmus(job)[0]
    if not fmus:
        return None
    from .master import own_temp_dir
    d = own_temp_dir("preload")
    os.environ[_PRELOAD_ENV] = json.dumps({"dir": str(d), "fmus": fmus})
    return d


def _sweep_fmus(job: Job) -> tuple[list[str], bool]:
    """The FMU files of ``job``'s scenario that exist (resolved, each once), and whether they all do."""
    fmus, complete = [], True
    for spec in job.raw.get("fmus", {}).values():
        try:
            p = _fmu_file(job, str(spec.get("fmu")))
        except RailFmuError:
            complete = False
            continue
        if not p.is_file():
            complete = False
        elif str(p.resolve()) not in fmus:
            fmus.append(str(p.resolve()))
    return fmus, complete


def _stamp(job: Job) -> tuple | None:
    """What identifies ``job``'s summary file as it is now (None: there is none), to tell a file this
    sweep's run wrote from one an earlier sweep left in the folder."""
    try:
        st = (Path(job.out_dir) / "runs" / f"{job.run_id}.json").stat()
    except OSError:
        return None
    return (st.st_ino, st.st_mtime_ns, st.st_size)


def _persisted(job: Job, before: tuple | None) -> dict | None:
    """The summary ``job``'s worker wrote before it ended, if it wrote one for this grid point since the
    sweep started (``before``: the file's :func:`_stamp` then; a file left by an earlier sweep is not
    this run's)."""
    now = _stamp(job)
    if now is None or now == before:
        return None
    try:
        return finished(job)
    except (ScenarioError, OSError):
        return None


def _drop_partial(job: Job, pid: int | None = None) -> None:
    """Remove the half-written files of a run that was ended (all of them when ``pid`` is None)."""
    for f in (Path(job.out_dir) / "runs").glob(f"{job.run_id}.*.{pid if pid is not None else '*'}.part"):
        f.unlink(missing_ok=True)


def _drop_all_partial(out_dir: Path) -> None:
    """Remove every half-written run file in ``out_dir/runs`` (under the lock: leftovers of a killed sweep)."""
    for f in (out_dir / "runs").glob("*.part"):
        f.unlink(missing_ok=True)


def _end_processes(procs: list) -> None:
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(5.0)
        if p.is_alive():
            p.kill()
            p.join()


def _stop_forkserver() -> None:
    """End the forkserver this process started (it would otherwise live until this process exits).

    Its workers are ended by then and it holds nothing to finalise (the preload folder is this process's to
    remove), so it is killed rather than told to exit: an exit tears its interpreter down (numba, numpy and
    the FMUs' modules, about 0.25 s) while the sweep waits. Its pid is this process's unreaped child until
    ``_stop`` collects it, so the signal cannot reach another process."""
    try:
        from multiprocessing import forkserver
        fs = getattr(forkserver, "_forkserver", None)
        pid = getattr(fs, "_forkserver_pid", None) if fs is not None else None
        if pid and hasattr(fs, "_stop"):
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
            fs._stop()
    except Exception:  # pragma: no cover - best effort: the server also ends when this process does
        pass


def run_sweep(sc: Scenario, out_dir: Path, *, workers: int = 1, scheduler: str | None = None,
              resume: bool = False, reduced: bool = False, fmu_dir: Path | None = None,
              progress: bool = True, stop_after: int | None = None,
              on_result: Callable[[dict], None] | None = None) -> list[dict]:
    """Run every grid point of ``sc``; return the summaries in grid order.

    A run that fails (an FMU refused a step, a worker died, a run could not start) is a summary with
    ``status = "failed"`` and the reason; the sweep goes on. SIGINT or SIGTERM stop the sweep: the running
    workers are ended, nothing unfinished is kept, and :class:`SweepInterrupted` carries the summaries of
    the runs that finished. ``<out_dir>/.sweep.lock`` refuses a second sweep into the same folder.

    Parameters
    ----------
    workers : int
        Local worker processes (1 runs in this process).
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``); overrides ``workers``.
    resume : bool
        Skip points already persisted in ``out_dir``.
    reduced : bool
        Use the axes' ``reduced`` values where given.
    stop_after : int, optional
        Stop after this many new runs (used to test interruption and resume).
    """
    if not sc.sweep:
        raise ScenarioError(f"{sc.where()}: has no [sweep] table; run it with 'railfmu run'")
    if workers < 1:
        raise ScenarioError(f"--workers = {workers} must be at least 1")
    out_dir = Path(out_dir)
    from .master import check_scenario, default_fmu_dir
    fmu_dir = Path(fmu_dir if fmu_dir is not None else default_fmu_dir()).resolve()
    jobs = jobs_for(sc, out_dir, reduced, fmu_dir)
    n = len(jobs)
    if n > MAX_RUNS:
        sizes = " x ".join(str(len(a.reduced if reduced and a.reduced else a.values)) for a in sc.sweep)
        raise ScenarioError(f"{sc.where()}: the grid has {sizes} = {n:.3g} runs, more than the {MAX_RUNS:g} a sweep "
                            f"may have; give fewer values on an axis, or split the sweep into several")
    local_pool = workers > 1 and not scheduler and n > 1
    with ExitStack() as stack:
        ctx = None
        if local_pool and _sweep_fmus(jobs[0])[1]:     # the workers' server starts now, its FMUs are there
            ctx = stack.enter_context(_worker_server(jobs[0]))
        # build missing built-in FMUs once, and check every value against their modelDescriptions, before any run
        check_scenario(sc, fmu_dir, log=lambda m: print(m, file=sys.stderr),
                       runs_at_once=1 if scheduler else workers)
        if local_pool and ctx is None:                 # after the build, so that it preloads the FMUs built
            ctx = stack.enter_context(_worker_server(jobs[0]))
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ScenarioError(f"--out {str(out_dir)!r}: cannot create the results folder ({e.strerror}); give a "
                                f"folder you can write to") from None
        with sweep_lock(out_dir):
            return _run_sweep_locked(sc, jobs, out_dir, workers, scheduler, resume, progress, stop_after,
                                     on_result, ctx)


def _run_sweep_locked(sc, jobs, out_dir, workers, scheduler, resume, progress, stop_after, on_result,
                      ctx) -> list[dict]:
    import itertools
    _drop_all_partial(out_dir)   # under the lock, a half-written file is a leftover of a sweep that was killed
    done: dict[str, dict] = {}
    started: dict[str, tuple[Job, tuple | None]] = {}   # the runs this sweep started, and their summary files then
    stop = StopFlag()
    bar = None
    try:
        with stop_on_signals(stop):     # from here on a signal stops the sweep with its message, whatever the phase
            if progress:
                from tqdm import tqdm
                bar = tqdm(total=len(jobs), desc=f"sweep {sc.name}", unit="run", file=sys.stderr)

            def got(s: dict) -> None:
                done[s["run_id"]] = s
                if bar:
                    bar.update(1)
                if on_result:
                    on_result(s)

            def failed(job: Job, message: str) -> None:
                got(failed_summary(sc, job, message))

            if resume:
                fp = fingerprint(jobs[0]) if len(jobs) else None
                for j in jobs:
                    if stop():
                        break
                    s = finished(j, fp)
                    if s is not None:
                        done[j.run_id] = s
                        if bar:
                            bar.update(1)

            def todo_iter():
                for j in jobs:
                    if j.run_id not in done:
                        started[j.run_id] = (j, _stamp(j))  # a summary already there is an earlier sweep's
                        yield j
            n_todo = len(jobs) - len(done)
            todo: Iterable[Job] = todo_iter()
            if stop_after is not None:
                todo, n_todo = itertools.islice(todo, stop_after), min(n_todo, stop_after)
            if stop():
                pass       # stopped while the finished runs were being read
            elif scheduler:
                _run_dask(sc, todo, scheduler, stop, got, failed)
            elif workers == 1 or n_todo <= 1:
                from .master import Interrupted, Unpacked
                unpacked = Unpacked()
                try:
                    for j in todo:
                        if stop():
                            break
                        try:
                            got(run_job(j, should_stop=stop, unpacked=unpacked))
                        except Interrupted:
                            break
                        except RailFmuError as e:
                            failed(j, str(e))
                finally:
                    unpacked.close()
            else:
                _run_local_pool(todo, ctx, workers, stop, got, failed,
                                lambda rid: started[rid][1] if rid in started else None)
    finally:
        if bar:
            bar.close()
    if stop():   # a run may have been persisted by its worker just before the worker was ended
        for rid, (j, before) in started.items():
            if rid not in done:
                s = _persisted(j, before)
                if s is not None:
                    done[rid] = s
    summaries = [done[r] for r in sorted(done)]      # run ids are zero-padded: their order is the grid's
    if stop():
        name = signal_name(stop.signum)
        raise SweepInterrupted(f"sweep {sc.name!r} stopped by {name}: {len(summaries)} of {len(jobs)} runs are "
                               f"complete in {out_dir / 'runs'}; the runs under way were ended and nothing of "
                               f"them was kept; continue with --resume", summaries, stop.signum)
    return summaries


#: How long connecting to a Dask scheduler may take [s] before the sweep is refused.
DASK_CONNECT_TIMEOUT = 10.0
#: How often a run on a Dask worker asks whether the sweep was stopped [s] (each ask is a round trip).
DASK_STOP_POLL = 0.5


def _dask_stop_asker(event_name: str) -> Callable[[], bool]:
    """On a Dask worker: whether the sweep's stop event is set, asked at most every :data:`DASK_STOP_POLL` s."""
    import time
    from distributed import Event
    ev = Event(event_name)
    state = {"at": 0.0, "set": False}

    def should_stop() -> bool:
        now = time.monotonic()
        if not state["set"] and now - state["at"] >= DASK_STOP_POLL:
            state["at"], state["set"] = now, bool(ev.is_set())
        return state["set"]
    return should_stop


def run_job_on_dask(job: Job, event_name: str) -> dict | None:
    """:func:`run_job` on a Dask worker; None if the sweep was stopped before the run finished (nothing kept)."""
    from .master import Interrupted
    try:
        return run_job(job, should_stop=_dask_stop_asker(event_name))
    except Interrupted:
        return None


def _run_dask(sc: Scenario, todo: Iterable[Job], scheduler: str, stop: StopFlag, got, failed) -> None:
    """The runs on a Dask cluster. A stop (SIGTERM, SIGINT) is seen within a second whatever the scheduler
    does; the runs under way are told to stop (a Dask event) and waited for, so that none writes its files
    after the sweep's summary."""
    import uuid
    try:
        from distributed import Client, Event, wait
    except ImportError:
        raise ScenarioError("--scheduler needs Dask's 'distributed' package: pip install distributed") from None
    try:
        client = Client(scheduler, timeout=DASK_CONNECT_TIMEOUT)
    except Exception as e:  # distributed raises OSError, TimeoutError or ValueError, with its own texts
        raise ScenarioError(f"--scheduler {scheduler!r}: cannot connect to a Dask scheduler there "
                            f"({type(e).__name__}: {str(e).splitlines()[0] if str(e) else 'no reason given'}); "
                            f"give the address the scheduler prints (tcp://host:8786) and check that it runs"
                            ) from None
    with client:
        event_name = f"railfmu-stop-{sc.name}-{uuid.uuid4().hex}"
        ev = Event(event_name, client=client)
        futs = {client.submit(run_job_on_dask, j, event_name, pure=False, key=f"{sc.name}-{j.run_id}"): j
                for j in todo}
        if not client.scheduler_info().get("workers"):
            print(f"sweep {sc.name}: the scheduler at {scheduler} has no workers yet; waiting for some "
                  f"(Ctrl-C or SIGTERM stops the sweep)", file=sys.stderr)
        pending = set(futs)
        while pending:
            if stop():
                ev.set()                                    # the runs under way stop at their next step
                busy = _processing(client)
                running = [f for f in pending if f.key in busy]
                try:
                    wait(running, timeout=DASK_CONNECT_TIMEOUT)
                except TimeoutError:
                    pass
                for fut in running:   # a run that finished before it saw the stop has written its files
                    if fut.status == "finished" and (s := fut.result()) is not None:
                        got(s)
                client.cancel(list(pending))
                return
            try:
                done_now, pending = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            pending = set(pending)
            for fut in done_now:
                try:
                    s = fut.result()
                except Exception as e:  # the run's own error, or its worker was lost
                    failed(futs[fut], f"{type(e).__name__}: {e}" if not isinstance(e, RailFmuError) else str(e))
                    continue
                if s is not None:
                    got(s)


def _processing(client) -> set:
    """The keys of the tasks the scheduler has given to workers (a queued task is only cancelled)."""
    try:
        return {k for keys in client.processing().values() for k in keys}
    except Exception:  # the scheduler went away: nothing more to wait for
        return set()
