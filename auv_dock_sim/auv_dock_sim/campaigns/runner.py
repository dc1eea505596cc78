"""Monte Carlo campaigns on dask.distributed (thesis 4.8, 5.5; docs/design.md §7 MC1-MC3).

A campaign is ``trials`` independent trials of one test: draw (:mod:`.sampling`), plan the perturbed
scenario with the chosen generator and fly it in the 6-DoF SITL
(:func:`auv_dock_sim.core.sitl.run_sitl`, hydrodynamic uncertainty in the simulator only), record
J, ES, solve time, docking errors and docked / why not.

Execution: a dask ``LocalCluster`` (worker processes with one thread each, as many as cores) or an
existing scheduler (``tcp://host:port``). Each worker thread builds its generator's NLP once and
re-solves it for every trial it runs. Every finished trial is appended at once to
``DIR/trials.jsonl`` (one JSON object a line, flushed and fsynced); ``resume`` skips the trial ids
already there, so an interrupted campaign continues without recomputing (a lock keeps two runs
from writing to one directory). A trial that raises is
recorded with its error and a traceback summary and never stops the campaign. ``DIR/campaign.json``
holds what defines the campaign (checked on resume) and one entry per run (wall time, workers).
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import json
import logging
import math
import os
import socket
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, TypedDict

from auv_dock_guidance.core.config import ConfigError, Scenario, load_scenario
from auv_dock_guidance.core.generators import Generator, make_generator
from auv_dock_guidance.core.problem import energy_saving_percent

from .sampling import ONLINE_TESTS, CampaignConfig, TrialDraw, apply_draw, draw_trial

__all__ = [
    "CampaignOutcome",
    "CampaignSpec",
    "TrialStore",
    "campaign_client",
    "run_campaign",
    "run_trial",
    "unique_trials",
]


TRIALS_FILE = "trials.jsonl"
META_FILE = "campaign.json"
LOCK_FILE = "campaign.lock"


@dataclass(frozen=True)
class CampaignSpec:
    """What defines a campaign (and must not change when it is resumed), except ``trials``.

    ``scenario``: a scenario name or path; ``config_dir``: the configuration directory (None: the
    default), both as strings so the spec is plain data for the workers and for JSON.
    """

    test: str
    scenario: str
    method: str
    seed: int
    trials: int
    uncertainty: float
    config_dir: str | None = None

    def identity(self) -> dict[str, Any]:
        """The fields a resumed campaign must share with the stored one."""
        d = dataclasses.asdict(self)
        d.pop("trials")
        return d


@dataclass(frozen=True)
class CampaignOutcome:
    """Result of :func:`run_campaign`: every stored record (sorted by index, at most ``trials``),
    how many trials this call ran, its wall time (s) and the number of worker threads."""

    spec: CampaignSpec
    directory: Path
    records: list[dict[str, Any]]
    ran: int
    wall_time_s: float
    workers: int


class _RunLog(TypedDict):
    """One entry of ``campaign.json``'s ``runs``: when a run started, how many trials it ran, on
    how many worker threads, its wall time (s) and whether it ran to the end."""

    started_utc: str
    trials_run: int
    workers: int
    wall_time_s: float
    completed: bool


# --------------------------------------------------------------------------------------------------
# Worker side
# --------------------------------------------------------------------------------------------------

_LOCAL = threading.local()


def _cached[T](key: tuple[Any, ...], build: Callable[[], T]) -> T:
    """Per worker thread memo (a generator's NLP is built once per thread, not per trial)."""
    cache: dict[tuple[Any, ...], Any] | None = getattr(_LOCAL, "cache", None)
    if cache is None:
        cache = _LOCAL.cache = {}
    if key not in cache:
        cache[key] = build()
    return cache[key]


def _traceback_summary(err: BaseException, frames: int = 6) -> list[str]:
    """The last ``frames`` frames as ``file:line in function`` plus ``Type: message``."""
    tb = traceback.extract_tb(err.__traceback__)[-frames:]
    lines = [f"{Path(f.filename).name}:{f.lineno} in {f.name}" for f in tb]
    return lines + [f"{type(err).__name__}: {err}"]


def _num(value: float | None) -> float | None:
    return float(value) if value is not None and math.isfinite(value) else None


def _base_record(spec: CampaignSpec, draw: TrialDraw) -> dict[str, Any]:
    return {
        "id": f"{spec.test}-{draw.index:05d}",
        "index": draw.index,
        "test": spec.test,
        "method": spec.method,
        "scenario": spec.scenario,
        "seed": spec.seed,
        "draw": draw.as_dict(),
    }


def error_record(
    spec: CampaignSpec, draw: TrialDraw, err: BaseException | str, summary: list[str] | None = None
) -> dict[str, Any]:
    """The record of a trial that raised (or whose worker was lost)."""
    record = _base_record(spec, draw)
    message = str(err) if isinstance(err, str) else f"{type(err).__name__}: {err}"
    record.update(
        {
            "status": "error",
            "docked": False,
            "success": False,
            "message": message,
            "error": {
                "type": "str" if isinstance(err, str) else type(err).__name__,
                "message": message,
                "traceback": summary or [],
            },
        }
    )
    return record


def run_trial(spec: CampaignSpec, draw: TrialDraw) -> dict[str, Any]:
    """Run one trial (on a worker): perturb, plan, fly; a JSON-ready record, never raises.

    Record keys: ``id, index, test, method, scenario, seed, draw`` (the trial's values),
    ``status`` (``"ok"`` | ``"error"``), ``docked, success, message`` (why not docked),
    ``plan_success``, ``J`` (the plan's cost, (4-9) for minimum energy; None for a failed plan),
    ``es_percent`` (ES = 100 (1 - sqrt J) of thesis 4.6; energy objective only),
    ``solve_time_s``, ``position_error_m`` and ``heading_error_deg`` (at arrival; None without
    one), ``trial_wall_time_s`` (in the worker, the NLP build included on its first trial),
    ``trial_cpu_time_s`` (CPU time of the worker thread: below the wall time when the cores are
    shared), ``worker`` (host:pid), ``sitl`` (:meth:`SitlResult.as_dict`), or ``error``
    {type, message, traceback} when the trial raised. An online test's trial
    (:data:`.sampling.ONLINE_TESTS`) flies the whole online loop instead (:func:`_online_record`).
    """
    # scipy etc. in the worker only
    from auv_dock_guidance.core.control import ControllerSettings

    from ..core.sitl import SitlSettings, run_sitl, scenario_sim_vehicle

    start, cpu = time.perf_counter(), time.thread_time()
    config_dir = Path(spec.config_dir) if spec.config_dir is not None else None
    try:
        nominal: Scenario = _cached(
            ("scenario", spec.scenario, spec.config_dir),
            lambda: load_scenario(spec.scenario, config_dir),
        )
        generator: Generator = _cached(
            ("generator", spec.method, spec.config_dir),
            lambda: make_generator(spec.method, config_dir),
        )
        scenario = apply_draw(nominal, draw)
        if spec.test in ONLINE_TESTS:
            record = _online_record(spec, draw, scenario, generator, config_dir)
        else:
            # the files every trial would read again (a draw changes none of them)
            result = run_sitl(
                scenario,
                spec.method,
                config_dir=config_dir,
                settings=_cached(("sitl", spec.config_dir), lambda: SitlSettings.load(config_dir)),
                seed=draw.sim_seed,
                uncertainty=draw.uncertainty,
                generator=generator,
                controller_settings=_cached(
                    ("controller", spec.config_dir), lambda: ControllerSettings.load(config_dir)
                ),
                sim_vehicle=_cached(
                    ("sim vehicle", spec.scenario, spec.config_dir),
                    lambda: scenario_sim_vehicle(nominal, config_dir),
                ),
            )
    except Exception as err:  # noqa: BLE001 -- a failing trial is data, never the campaign's end
        record = error_record(spec, draw, err, _traceback_summary(err))
    else:
        if spec.test in ONLINE_TESTS:
            return _finish(record, start, cpu)
        sitl = result.as_dict()
        planned = result.plan.success  # a failed plan's cost is no J
        cost = float(result.plan.cost) if planned else math.nan
        energy = nominal.objective.kind == "energy"
        record = _base_record(spec, draw)
        record.update(
            {
                "status": "ok",
                "docked": result.docked,
                "success": result.success,
                "message": result.message,
                "plan_success": planned,
                "J": _num(cost),
                "es_percent": _num(energy_saving_percent(cost)) if energy and cost >= 0.0 else None,
                "solve_time_s": result.plan_solve_time_s,
                "position_error_m": result.errors.position_m if result.errors else None,
                "heading_error_deg": math.degrees(result.errors.heading_rad)
                if result.errors
                else None,
                "sitl": sitl,
            }
        )
    return _finish(record, start, cpu)


def _finish(record: dict[str, Any], start: float, cpu: float) -> dict[str, Any]:
    record["trial_wall_time_s"] = time.perf_counter() - start
    record["trial_cpu_time_s"] = time.thread_time() - cpu
    record["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return record


def _online_record(
    spec: CampaignSpec,
    draw: TrialDraw,
    scenario: Scenario,
    generator: Generator,
    config_dir: Path | None,
) -> dict[str, Any]:
    """One online trial (:func:`auv_dock_sim.core.online.run_online`, the trial's seed for the
    USBL, navigation noise and hydrodynamics): the keys of an MC record (``J``: the last solved
    plan's cost; ``solve_time_s``: the median solve; ``sitl``: None) plus ``aim_error_m`` (the
    estimate the last plan aimed at against the true station) and ``online`` (counts, worst
    solve, the verdict's capture and no-fly figures)."""
    from ..core.online import OnlineSetup, run_online

    setup: OnlineSetup = _cached(
        ("online-setup", spec.scenario, spec.config_dir),
        lambda: OnlineSetup.load(scenario, config_dir),
    )
    result = run_online(
        scenario,
        seed=draw.sim_seed,
        uncertainty=draw.uncertainty,
        config_dir=config_dir,
        setup=setup,
        generator=generator,
    )
    v = result.verdict
    solves = [o for o in result.plans if o.phase == "homing"]
    accepted = [o for o in solves if o.accepted]
    cost = float(accepted[-1].result.cost) if accepted else math.nan
    times = sorted(o.solve_time_s for o in solves)
    record = _base_record(spec, draw)
    record.update(
        {
            "status": "ok",
            "docked": v.docked,
            "success": v.arrived,
            "message": v.message,
            "plan_success": bool(accepted),
            "J": _num(cost),
            "es_percent": _num(energy_saving_percent(cost))
            if scenario.objective.kind == "energy" and cost >= 0.0
            else None,
            "solve_time_s": times[len(times) // 2] if times else None,
            "position_error_m": v.errors.position_m if v.errors else None,
            "heading_error_deg": math.degrees(v.errors.heading_rad) if v.errors else None,
            "aim_error_m": _num(result.aim_error_m),
            "sitl": None,
            "online": {
                "plans": len(result.plans),
                "plans_accepted": sum(o.accepted for o in result.plans),
                "reanchors": sum(o.phase == "terminal" and o.accepted for o in result.plans),
                "fixes": result.fixes,
                "fixes_accepted": result.fixes_accepted,
                "max_solve_time_s": times[-1] if times else None,
                "capture_radial_m": _num(v.capture.radial_m),
                "nfz_min_clearance_m": _num(v.nfz_min_clearance_m),
                "tolerances": v.tolerances,
                "sim_time_s": result.sim_time_s,
            },
        }
    )
    return record


# --------------------------------------------------------------------------------------------------
# Persistence
# --------------------------------------------------------------------------------------------------


class TrialStore:
    """``DIR/trials.jsonl``: one trial record a line, appended and fsynced as each trial ends.

    A last line cut off by an interruption (no newline, not JSON) is dropped on :meth:`load`; the
    file is truncated to its last complete record so the next append starts on a fresh line.
    """

    def __init__(self, directory: Path) -> None:
        self.path = Path(directory) / TRIALS_FILE

    def load(self) -> list[dict[str, Any]]:
        """Every complete record in the file (file order). Raises ConfigError on a corrupt line
        other than the last."""
        if not self.path.is_file():
            return []
        data = self.path.read_bytes()
        body, newline, tail = data.rpartition(b"\n")
        records: list[dict[str, Any]] = []
        for number, line in enumerate((body + newline).split(b"\n"), start=1):
            if line.strip():
                try:
                    records.append(json.loads(line))
                except json.JSONDecodeError:
                    raise ConfigError(self.path, f"line {number}", "not a JSON record") from None
        if tail.strip():
            try:
                records.append(json.loads(tail))
            except json.JSONDecodeError:  # the write an interruption cut off
                with open(self.path, "r+b") as fh:
                    fh.truncate(len(body + newline))
            else:
                with open(self.path, "ab") as fh:
                    fh.write(b"\n")
        return records

    def append(self, record: dict[str, Any]) -> None:
        """Append one record durably (write, flush, fsync)."""
        line = json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n"
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())


def unique_trials(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One record per trial index (the first stored), sorted by index."""
    seen: dict[int, dict[str, Any]] = {}
    for r in records:
        seen.setdefault(int(r["index"]), r)
    return [seen[i] for i in sorted(seen)]


@contextlib.contextmanager
def _exclusive(directory: Path) -> Iterator[None]:
    """Hold ``DIR/campaign.lock`` (flock) so two runs never append to one campaign."""
    with open(directory / LOCK_FILE, "a+b") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(
                directory, "", "another campaign run is writing to this directory"
            ) from None
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def _write_json(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def read_meta(directory: Path) -> dict[str, Any] | None:
    """``DIR/campaign.json`` (None when absent)."""
    path = Path(directory) / META_FILE
    if not path.is_file():
        return None
    try:
        data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise ConfigError(path, "", f"not JSON ({err})") from None
    return data


def _check_resumable(
    directory: Path, spec: CampaignSpec, stored: int, resume: bool
) -> dict[str, Any]:
    meta = read_meta(directory) or {}
    if stored and not resume:
        raise ConfigError(
            directory / TRIALS_FILE,
            "",
            f"holds {stored} trials already; pass "
            "--resume to continue that campaign, or choose another --out",
        )
    old = meta.get("spec")
    if old is not None:
        for key, value in spec.identity().items():
            if old.get(key) != value:
                raise ConfigError(
                    directory / META_FILE,
                    f"spec.{key}",
                    f"the stored campaign has {old.get(key)!r}, this one {value!r}; "
                    "use another --out",
                )
    return meta


# --------------------------------------------------------------------------------------------------
# Client side
# --------------------------------------------------------------------------------------------------


def usable_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


@contextlib.contextmanager
def campaign_client(
    workers: int | None = None, scheduler: str | None = None, processes: bool = True
) -> Iterator[Any]:
    """A dask ``Client``: connected to ``scheduler`` if given, else to a new ``LocalCluster`` of
    ``workers`` (default: the cores) single-threaded worker processes, logs at ERROR only and no
    dashboard. ``processes=False`` runs the workers as threads of this process (tests)."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler) as client:
            yield client
        return
    n = workers if workers is not None else usable_cores()
    # no dashboard; the scheduler's small HTTP server on a free port, not on the busy 8787
    with (
        LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=processes,
            silence_logs=logging.ERROR,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": ":0"},
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def worker_threads(client: Any) -> int:
    """Total worker threads of the cluster the client is connected to."""
    return int(sum(client.nthreads().values()))


def run_campaign(
    spec: CampaignSpec,
    config: CampaignConfig,
    directory: Path,
    *,
    client: Any | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
) -> CampaignOutcome:
    """Run (or resume) a campaign and persist every trial under ``directory``.

    Parameters
    ----------
    spec : the campaign; ``config`` : the ranges its trials are drawn from.
    directory : where ``trials.jsonl`` and ``campaign.json`` live (created).
    client : an existing dask Client (else one from :func:`campaign_client` for this call).
    workers, scheduler : for that client (``workers`` default: the cores).
    resume : continue a stored campaign; without it a directory holding trials is refused.
    progress : a tqdm bar with ETA on stderr.

    Raises
    ------
    ConfigError
        Trials stored without ``resume``, a stored campaign that differs from ``spec``, or
        another run holding the directory.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    with _exclusive(directory):
        return _run_locked(spec, config, directory, client, workers, scheduler, resume, progress)


def _run_locked(
    spec: CampaignSpec,
    config: CampaignConfig,
    directory: Path,
    client: Any | None,
    workers: int | None,
    scheduler: str | None,
    resume: bool,
    progress: bool,
) -> CampaignOutcome:
    store = TrialStore(directory)
    stored = store.load()
    meta = _check_resumable(directory, spec, len(stored), resume)
    meta["spec"] = spec.identity()
    meta.setdefault("runs", [])
    _write_json(directory / META_FILE, meta)

    done = {int(r["index"]) for r in stored}
    todo = [i for i in range(spec.trials) if i not in done]
    records = list(stored)
    start = time.perf_counter()
    run: _RunLog = {
        "started_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "trials_run": 0,
        "workers": 0,
        "wall_time_s": 0.0,
        "completed": False,
    }

    def keep(record: dict[str, Any]) -> None:
        store.append(record)
        records.append(record)
        run["trials_run"] += 1

    try:
        if todo:
            _execute(
                spec,
                config,
                todo,
                keep,
                run,
                client,
                workers,
                scheduler,
                progress,
                docked=sum(bool(r.get("docked")) for r in stored),
            )
        run["completed"] = True
    finally:  # an interrupted run is logged too (its trials are stored already)
        run["wall_time_s"] = time.perf_counter() - start
        meta["runs"].append(run)
        _write_json(directory / META_FILE, meta)
    return CampaignOutcome(
        spec=spec,
        directory=directory,
        records=[r for r in unique_trials(records) if int(r["index"]) < spec.trials],
        ran=run["trials_run"],
        wall_time_s=run["wall_time_s"],
        workers=run["workers"],
    )


def _execute(
    spec: CampaignSpec,
    config: CampaignConfig,
    todo: list[int],
    keep: Callable[[dict[str, Any]], None],
    run: _RunLog,
    client: Any | None,
    workers: int | None,
    scheduler: str | None,
    progress: bool,
    docked: int,
) -> None:
    """Submit trials ``todo`` and ``keep`` each record as it arrives; ``run["workers"]`` is set
    to the cluster's worker thread count."""
    from distributed import as_completed
    from tqdm import tqdm

    draws = {i: draw_trial(config, spec.test, spec.seed, i, spec.uncertainty) for i in todo}
    with contextlib.ExitStack() as stack:
        if client is None:
            client = stack.enter_context(campaign_client(workers, scheduler))
        run["workers"] = worker_threads(client)
        bar = stack.enter_context(
            tqdm(
                total=spec.trials,
                initial=spec.trials - len(todo),
                desc=f"{spec.test} {spec.method}",
                unit="trial",
                file=sys.stderr,
                disable=not progress,
                dynamic_ncols=True,
            )
        )
        futures = client.map(run_trial, [spec] * len(todo), [draws[i] for i in todo], pure=False)
        index_of = {f.key: i for f, i in zip(futures, todo)}
        try:
            for future in as_completed(futures):
                i = index_of[future.key]
                if future.status == "error":  # the worker was lost, or dask failed the task
                    err = future.exception()
                    record = error_record(
                        spec, draws[i], err, _traceback_summary(err) if err else None
                    )
                else:
                    record = future.result()
                future.release()
                keep(record)
                docked += bool(record.get("docked"))
                bar.set_postfix(docked=docked, refresh=False)
                bar.update()
        finally:
            client.cancel(futures)  # an interrupted run leaves nothing running on the cluster
