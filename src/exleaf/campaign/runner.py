"""Executing a campaign: any ``concurrent.futures.Executor``, resumable, one writer of results.

The runner is the only process that writes the results folder.  It submits runs to an
executor (a local process pool by default, a Dask cluster through
``distributed.Client.get_executor()``), keeps a bounded number in flight, and writes each
result atomically (:class:`~exleaf.campaign.store.ResultStore`) as soon as it comes back.
Hence:

* killed at any instant (kill -9), the folder holds only whole results; started again, the
  runner skips every run with a result and executes the others, each exactly once more at
  most: a run that was in flight when the campaign died left no result, so it is the only
  kind that runs again (from scratch);
* a failing run (solver error, bad record, impossible parameters) is a result with its error
  and does not stop the others; runs that need its parameters are recorded as failed with
  the reason, without running; ``retry_failed`` runs failed ones again;
* a worker process that dies takes the local pool with it: the pool is rebuilt and the runs
  it held are submitted once more; a run that kills a worker twice is recorded as failed.

Records are read by the runner and shipped with the task (a Dask worker on another machine
need not see the records folder); model and hanger files are read by the worker from the
same path (a shared file system).
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, ProcessPoolExecutor, wait
from contextlib import contextmanager
from pathlib import Path

from ..errors import ExleafError
from ..io import read_record
from ..params import load_params
from .expand import Plan, Run, expand
from .spec import load_campaign
from .store import ResultStore
from .tasks import execute, warm_up

# -- executors ---------------------------------------------------------------------------------


def _watch_runner(runner: int) -> None:
    while True:
        time.sleep(0.5)
        try:
            os.kill(runner, 0)
        except ProcessLookupError:  # the runner was killed: do not linger as an orphan
            os._exit(1)


def _init_worker(runner: int) -> None:
    # Ctrl-C is the runner's to handle: a worker interrupted inside an Exudyn solve printed
    # Exudyn's "STATIC SOLVER FAILED" banner on stdout; the runner stops the workers instead
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # the worker's parent is the fork server, which lives as long as its children do, so
    # the worker watches the runner itself
    threading.Thread(target=_watch_runner, args=(runner,), daemon=True).start()
    warm_up()


def pause(seconds: float) -> int:
    """Sleep and return the worker's pid (used to start and warm every worker of a pool)."""
    time.sleep(seconds)
    return os.getpid()


def _forkserver():
    """The fork server context; its server imports :mod:`exleaf.campaign._preload` once."""
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["exleaf.campaign._preload"])
    return ctx


class _LocalPool:
    """A process pool that can be rebuilt when a worker dies."""

    def __init__(self, workers: int):
        self.workers = workers
        self.description = f"local processes ({workers})"
        self.executor = self._new()

    def _new(self):
        return ProcessPoolExecutor(max_workers=self.workers, mp_context=_forkserver(), initializer=_init_worker, initargs=(os.getpid(),))

    def restart(self) -> None:
        self.executor.shutdown(wait=False, cancel_futures=True)
        self.executor = self._new()

    def close(self) -> None:
        self.executor.shutdown(wait=True, cancel_futures=True)

    def abort(self) -> None:
        """Stop now (Ctrl-C): cancel what is queued and end the workers without waiting for
        their runs (a run cut short is not saved, so a rerun resumes with it)."""
        processes = list((getattr(self.executor, "_processes", None) or {}).values())
        self.executor.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()


class _DaskPool:
    """A Dask client's executor; ``scheduler`` "local" starts a LocalCluster of ``workers``."""

    def __init__(self, scheduler: str, workers: int):
        import logging

        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ExleafError("--scheduler needs dask.distributed: pip install 'dask[distributed]'") from None
        self.cluster = None
        if scheduler == "local":
            import dask

            _forkserver()
            # workers forked from the warm fork server start in a fraction of a spawn's time
            with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
                self.cluster = LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
                )
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(scheduler, timeout=20)
            except (OSError, TimeoutError, ValueError) as e:
                raise ExleafError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None
        n = len(self.client.scheduler_info().get("workers", {}))
        self.workers = max(1, n)
        self.description = f"dask {'local cluster' if self.cluster else scheduler} ({self.workers} workers)"
        self.client.run(warm_up)
        self.executor = self.client.get_executor(pure=False)

    def restart(self) -> None:
        raise ExleafError("the Dask executor broke; start the campaign again to resume")

    def close(self) -> None:
        self.executor.shutdown(wait=False)
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class ExecutorChoice:
    """Which executor runs the campaign.

    Parameters
    ----------
    workers : int, optional
        Worker processes (default: the machine's cores).  For a Dask scheduler address, the
        cluster's workers are used and this is ignored.
    scheduler : str, optional
        None: local process pool; ``"local"``: a Dask LocalCluster; else a Dask scheduler
        address (``tcp://host:8786``).
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        if workers is not None and workers < 1:
            raise ExleafError(f"--workers must be at least 1, got {workers}")
        self.workers = workers or os.cpu_count() or 1
        self.scheduler = scheduler

    @property
    def can_resize(self) -> bool:
        return self.scheduler in (None, "local")

    @contextmanager
    def open(self, workers: int | None = None):
        w = workers or self.workers
        pool = _LocalPool(w) if self.scheduler is None else _DaskPool(self.scheduler, w)
        interrupted = False
        try:
            yield pool
        except KeyboardInterrupt:
            interrupted = True
            raise
        finally:
            (pool.abort if interrupted and hasattr(pool, "abort") else pool.close)()


# -- payloads ----------------------------------------------------------------------------------


@functools.lru_cache(maxsize=64)
def _record(path: str, mtime_ns: int) -> dict:
    df = read_record(path)
    return {c: df[c].to_numpy(dtype=float) for c in ("time", "displacement", "force")}


def _inputs(paths: dict, params: dict | None) -> dict:
    record = Path(paths["record"])
    inputs = {"record": _record(str(record), record.stat().st_mtime_ns)}
    if "params" in paths:
        inputs["params"] = load_params(paths["params"]).to_dict()
    elif params is not None:
        inputs["params"] = params
    if "model" in paths:
        inputs["model_path"] = str(Path(paths["model"]).resolve())
    if "hangers" in paths:
        inputs["hangers_path"] = str(Path(paths["hangers"]).resolve())
    return inputs


def payload(run: Run, results: dict) -> dict:
    """What a worker gets for ``run``: its spec with the inputs (record arrays, parameters)."""
    params = results[run.depends]["params"] if run.depends else None
    if run.task == "optimise":
        base = params if params is not None else load_params(run.paths["params"]).to_dict()
        spec = dict(
            run.spec, inputs={"params": base}, cases=[dict(case, inputs=_inputs(p, base)) for case, p in zip(run.spec["cases"], run.paths["cases"])]
        )
    else:
        spec = dict(run.spec, inputs=_inputs(run.paths, params))
    return {"id": run.id, "task": run.task, "spec": spec}


def failed(run: Run, error: str) -> dict:
    return {
        "id": run.id,
        "status": "failed",
        "error": error,
        "metrics": None,
        "row": {},
        "params": None,
        "trace": None,
        "cost_s": None,
        "run_s": 0.0,
        "host": None,
        "pid": None,
    }


# -- the loop ----------------------------------------------------------------------------------


def _progress_bar(total: int, name: str, skipped: int, enabled):
    from tqdm import tqdm

    desc = f"{name}" + (f" ({skipped} done before)" if skipped else "")
    return tqdm(
        total=total,
        desc=desc,
        unit="run",
        file=sys.stderr,
        disable=None if enabled is None else not enabled,
        dynamic_ncols=True,
        smoothing=0.05,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} {postfix} [{elapsed}<{remaining}, {rate_fmt}]",
    )


def execute_plan(plan: Plan, folder, choice: ExecutorChoice, progress=None, retry_failed: bool = False) -> dict:
    """Run every run of ``plan`` that has no result in ``folder`` yet.

    Parameters
    ----------
    plan : Plan
    folder : str or Path
        Results folder (created; one campaign per folder).
    choice : ExecutorChoice
    progress : bool or None
        Progress bar on stderr (None: only when stderr is a terminal).
    retry_failed : bool
        Run again the runs recorded as failed.

    Returns
    -------
    dict
        The session record (also appended to ``sessions.jsonl`` when it ran something, so a
        rerun of a finished campaign changes no file): executor, workers, runs executed,
        failed, skipped, wall time [s], throughput [runs/min].
    """
    store = ResultStore(folder)
    store.prepare(plan)
    session = store.next_session()
    results = {r.id: store.result(r.id) for r in plan.runs}
    todo = [r for r in plan.runs if results[r.id] is None or (retry_failed and results[r.id]["status"] == "failed")]
    for r in todo:
        results[r.id] = None
    skipped = len(plan.runs) - len(todo)
    for r in plan.runs if todo else ():  # a session that runs nothing leaves no trace
        if results[r.id] is not None:
            store.log(session, "skip", r.id)
    counts = {"ok": 0, "failed": 0}
    attempts: dict[str, int] = {}
    t0 = time.perf_counter()
    bar = _progress_bar(len(todo), plan.campaign.name, skipped, progress)

    def finish(res: dict) -> None:
        store.save(res)
        results[res["id"]] = res
        store.log(session, "done" if res["status"] == "ok" else "failed", res["id"])
        counts[res["status"]] += 1
        bar.set_postfix_str(f"done {counts['ok']}, failed {counts['failed']}", refresh=False)
        bar.update(1)

    description, workers = "nothing to run", choice.workers
    try:
        if todo:
            with choice.open() as pool:
                description, workers = pool.description, pool.workers
                _loop(plan, todo, results, pool, store, session, finish, attempts)
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    executed = counts["ok"] + counts["failed"]
    record = {
        "session": session,
        "executor": description,
        "workers": workers,
        "runs": executed,
        "ok": counts["ok"],
        "failed": counts["failed"],
        "skipped": skipped,
        "wall_s": wall,
        "runs_per_minute": 60.0 * executed / wall if executed and wall > 0 else None,
        "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    if todo:
        store.add_session(record)
    return record


def _loop(plan, todo, results, pool, store, session, finish, attempts):
    window = max(4, 3 * pool.workers)
    pending = list(todo)
    inflight: dict = {}
    while pending or inflight:
        i = 0
        while i < len(pending) and len(inflight) < window:
            run = pending[i]
            dep = results.get(run.depends) if run.depends else None
            if run.depends and dep is None:
                i += 1  # its identification has not finished yet
                continue
            pending.pop(i)
            if dep is not None and dep["status"] != "ok":
                finish(failed(run, f"not run: its identification ({run.depends}) failed: {dep['error']}"))
                continue
            try:
                job = payload(run, results)
            except ExleafError as e:
                finish(failed(run, str(e)))
                continue
            inflight[pool.executor.submit(execute, job)] = run
            store.log(session, "submit", run.id)
        if not inflight:
            if pending:
                raise RuntimeError("runs wait for an identification that is not part of the campaign")
            break
        done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
        lost = []
        for fut in done:
            run = inflight.pop(fut)
            try:
                res = fut.result()
            except BrokenExecutor:
                lost.append(run)
                continue
            except Exception as e:  # noqa: BLE001 - the executor's own failure (worker killed, pickling)
                res = failed(run, f"executor error: {type(e).__name__}: {e}")
            finish(res)
        if lost:
            lost += list(inflight.values())
            inflight.clear()
            pool.restart()
            for run in reversed(lost):
                attempts[run.id] = attempts.get(run.id, 0) + 1
                if attempts[run.id] > 1:
                    finish(failed(run, "a worker process died while running it (twice)"))
                else:
                    pending.insert(0, run)


# -- throughput ----------------------------------------------------------------------------------


def measure_throughput(plan: Plan, folder, choice: ExecutorChoice, worker_counts, sample: int) -> dict:
    """Runs per minute at each worker count, on a sample of the campaign's finished runs.

    The first ``sample`` evaluation runs that finished are executed again at each worker count
    (their results are discarded: this is a measurement, the table is not touched), on a pool
    that has been started and warmed first, timed from the first submission to the last
    result.  Written to ``throughput.json``.
    """
    store = ResultStore(folder)
    results = {r.id: store.result(r.id) for r in plan.runs}
    finished = [r for r in plan.runs if r.task == "evaluate" and (results[r.id] or {}).get("status") == "ok"]
    chosen = finished[:: max(1, len(finished) // max(1, sample))][:sample]  # spread over the campaign
    data = {
        "sample": len(chosen),
        "cpu_count": os.cpu_count(),
        "rows": [],
        "load_average_before": os.getloadavg()[0],
        "method": "the same sample of finished runs (spread over the campaign) executed again at "
        "each worker count on a warm pool; wall time from first submission to last result",
    }
    if not chosen:
        data["note"] = "no finished evaluation run to time"
    elif not choice.can_resize:
        data["note"] = "worker counts of a remote Dask cluster are not set by exleaf; not measured"
    else:
        jobs = [payload(r, results) for r in chosen]
        for w in worker_counts:
            with choice.open(workers=w) as pool:
                list(pool.executor.map(pause, [0.2] * (2 * w)))
                t0 = time.perf_counter()
                futures = [pool.executor.submit(execute, j) for j in jobs]
                busy = sum(f.result()["run_s"] for f in futures)
                wall = time.perf_counter() - t0
                data["executor"] = pool.description.split(" (")[0]
            # busy_s: the runs' own wall times summed; if it grows with the worker count, the
            # workers compete for the cores (with each other or with other work on the machine)
            data["rows"].append(
                {
                    "workers": w,
                    "runs": len(jobs),
                    "wall_s": wall,
                    "runs_per_minute": 60.0 * len(jobs) / wall,
                    "busy_s": busy,
                    "load_average": os.getloadavg()[0],
                }
            )
        base = data["rows"][0]
        for row in data["rows"]:
            row["speedup"] = row["runs_per_minute"] / base["runs_per_minute"]
            row["efficiency"] = row["speedup"] / (row["workers"] / base["workers"])
    store.write_json("throughput.json", data)
    return data


# -- the whole campaign ------------------------------------------------------------------------


def check_plan_records(plan: Plan, accept_unusual: bool = False) -> int:
    """Refuse, before any run, a record of the plan that does not look like a leaf spring's
    in SI units with compression negative (:func:`exleaf.analysis.record_checks.check_record`);
    returns how many distinct records were checked."""
    from ..analysis.record_checks import check_record

    paths = set()
    for run in plan.runs:
        cases = run.paths.get("cases") if run.task == "optimise" else [run.paths]
        paths.update(str(p["record"]) for p in cases or () if isinstance(p, dict) and "record" in p)
    for path in sorted(paths):
        try:
            rec = _record(path, Path(path).stat().st_mtime_ns)
        except ExleafError:  # an unreadable record fails its own runs (and only those), with its reason
            continue
        check_record(rec["displacement"], rec["force"], f"record {path}", accept_unusual)
    return len(paths)


def run_campaign(
    campaign_file,
    folder=None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress=None,
    retry_failed: bool = False,
    scaling=None,
    report: bool = True,
    accept_unusual: bool = False,
) -> dict:
    """Validate, expand, execute, tabulate and report a campaign file.

    Parameters
    ----------
    campaign_file : str or Path
    folder : str or Path, optional
        Results folder (default ``campaign-results/<name>`` in the current folder).
    workers, scheduler
        See :class:`ExecutorChoice`.
    progress : bool or None
        Progress bar (None: when stderr is a terminal).
    retry_failed : bool
        Run the failed runs again.
    scaling : sequence of int, optional
        Worker counts for the throughput measurement (default: the campaign's ``scaling``).
    report : bool
        Write the HTML report and the Markdown summary.
    accept_unusual : bool
        Run on records that look like mm, kN or compression positive (:func:`check_plan_records`).

    Returns
    -------
    dict
        ``folder``, ``session`` (see :func:`execute_plan`), ``runs``, ``failed``, ``files``.
    """
    campaign = load_campaign(campaign_file)
    plan = expand(campaign)  # every input checked before any run
    check_plan_records(plan, accept_unusual)
    folder = Path(folder) if folder else Path("campaign-results") / campaign.name
    choice = ExecutorChoice(workers, scheduler)
    session = execute_plan(plan, folder, choice, progress=progress, retry_failed=retry_failed)
    store = ResultStore(folder)
    table = store.table()
    files = store.write_table(table)
    from .analysis import sensitivity_table

    sens = sensitivity_table(store)
    if sens is not None:
        from ..io import write_csv

        write_csv(sens, folder / "sensitivity.csv")
        files.append(folder / "sensitivity.csv")
    counts = list(scaling) if scaling is not None else list(campaign.scaling)
    if counts:
        measure_throughput(plan, folder, choice, counts, campaign.scaling_sample)
        files.append(folder / "throughput.json")
    if report:
        from .report import write_report

        files += write_report(folder)
    return {"folder": folder, "session": session, "runs": len(table), "failed": int((table["status"] == "failed").sum()), "files": files}
