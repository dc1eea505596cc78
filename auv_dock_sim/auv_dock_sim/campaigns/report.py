"""Summaries of persisted Monte Carlo campaigns (thesis 4.8, 5.5): success rate and mean / std of
J, ES, solve time and the arrival errors, per test and method, computed from ``DIR/trials.jsonl``
only, so ``auv-dock report DIR`` reproduces what ``auv-dock campaign`` printed.

Statistics are over the trials that have the value (a trial that raised or never arrived has no
arrival errors); ``std`` is the sample standard deviation (ddof = 1; None below two values).
``success_rate`` = docked / trials recorded. A failure is a trial that did not dock, or raised.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .runner import TRIALS_FILE, TrialStore, read_meta, unique_trials

__all__ = ["campaign_dirs", "load_campaign", "render_report", "stats", "summarize"]

#: Metrics summarised as {mean, std} and those that also report their max.
MEAN_STD = ("J", "es_percent", "solve_time_s")
MEAN_STD_MAX = ("position_error_m", "heading_error_deg", "aim_error_m")


def campaign_dirs(path: Path) -> list[Path]:
    """``path`` itself if it holds ``trials.jsonl``, else every directory below it that does
    (sorted), e.g. the ``mc1/ mc2/ mc3/`` of ``auv-dock campaign --test all``."""
    path = Path(path)
    if (path / TRIALS_FILE).is_file():
        return [path]
    return sorted(p.parent for p in path.rglob(TRIALS_FILE))


def load_campaign(directory: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """``campaign.json`` (``{}`` if absent) and the unique trial records of a campaign directory."""
    return read_meta(directory) or {}, unique_trials(TrialStore(directory).load())


def stats(values: Sequence[float | None], with_max: bool = False) -> dict[str, Any]:
    """``{mean, std[, p95, max], n}`` of the finite values (None entries and NaN skipped)."""
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    out: dict[str, Any] = {
        "mean": float(v.mean()) if v.size else None,
        "std": float(v.std(ddof=1)) if v.size > 1 else None,
    }
    if with_max:
        out["p95"] = float(np.percentile(v, 95.0)) if v.size else None
        out["max"] = float(v.max()) if v.size else None
    out["n"] = int(v.size)
    return out


def _failure(r: dict[str, Any]) -> dict[str, Any]:
    reason = r.get("message", "")
    return {
        "id": r["id"],
        "index": r["index"],
        "status": r.get("status"),
        "reason": reason,
        "position_error_m": r.get("position_error_m"),
        "heading_error_deg": r.get("heading_error_deg"),
        "draw": r.get("draw"),
    }


def summarize(
    records: Sequence[dict[str, Any]], meta: dict[str, Any] | None = None, **extra: Any
) -> dict[str, Any]:
    """The JSON summary of one campaign's records.

    Keys: ``test, method, scenario, seed, trials, docked, success_rate, errors`` (trials that
    raised), ``failures`` (list of ``{id, index, status, reason, position_error_m,
    heading_error_deg, draw}``), ``J, es_percent, solve_time_s`` ({mean, std, n}),
    ``position_error_m, heading_error_deg, aim_error_m`` ({mean, std, p95, max, n}; the aim
    error of online trials only), ``wall_time_s`` and
    ``workers`` (from ``meta``'s runs: summed wall time, largest worker count; None if unknown),
    ``tolerances``; ``extra`` keys are added as given (they override).
    """
    meta = meta or {}
    spec = meta.get("spec", {})
    first = records[0] if records else {}
    runs = meta.get("runs", [])
    n = len(records)
    docked = sum(bool(r.get("docked")) for r in records)
    tolerances = next(
        (
            (r.get("sitl") or r.get("online") or {}).get("tolerances")
            for r in records
            if r.get("sitl") or r.get("online")
        ),
        None,
    )
    out: dict[str, Any] = {
        "test": spec.get("test", first.get("test")),
        "method": spec.get("method", first.get("method")),
        "scenario": spec.get("scenario", first.get("scenario")),
        "seed": spec.get("seed", first.get("seed")),
        "uncertainty": spec.get("uncertainty"),
        "trials": n,
        "docked": docked,
        "success_rate": docked / n if n else None,
        "errors": sum(r.get("status") == "error" for r in records),
        "failures": [_failure(r) for r in records if not r.get("docked")],
    }
    for key in MEAN_STD:
        out[key] = stats([r.get(key) for r in records])
    for key in MEAN_STD_MAX:
        out[key] = stats([r.get(key) for r in records], with_max=True)
    out["wall_time_s"] = float(sum(run["wall_time_s"] for run in runs)) if runs else None
    out["workers"] = max((run["workers"] for run in runs), default=None) if runs else None
    out["tolerances"] = tolerances
    out.update(extra)
    return out


def render_report(
    path: Path, out_dir: Path | None = None, figures: bool = True
) -> tuple[dict[str, Any], list[Path]]:
    """Summaries and figures of the campaign(s) under ``path`` (:func:`campaign_dirs`).

    Returns the JSON report -- the summary itself for one campaign, else
    ``{"campaigns": {relative dir: summary}}`` -- and the figures written to ``out_dir``
    (default: ``path``): ``summary.png`` and one ``<test>_<method>_trials.png`` per campaign.

    Raises
    ------
    ConfigError
        If no campaign is found under ``path``.
    """
    from auv_dock_guidance.core.config import ConfigError

    path = Path(path)
    dirs = campaign_dirs(path)
    if not dirs:
        raise ConfigError(path, "", f"no campaign found (no {TRIALS_FILE} in or below it)")
    out = Path(out_dir) if out_dir is not None else path
    loaded = [(d, *load_campaign(d)) for d in dirs]
    summaries = [summarize(records, meta) for _, meta, records in loaded]
    written: list[Path] = []
    if figures:
        from .figures import plot_summary, plot_trials  # matplotlib only when drawing

        out.mkdir(parents=True, exist_ok=True)
        written.append(plot_summary(summaries, out / "summary.png"))
        for (_, _, records), s in zip(loaded, summaries):
            written.append(plot_trials(records, s, out / f"{s['test']}_{s['method']}_trials.png"))
    if len(dirs) == 1:
        report: dict[str, Any] = summaries[0]
    else:
        report = {"campaigns": {str(d.relative_to(path)): s for d, s in zip(dirs, summaries)}}
    report["figures"] = [str(p) for p in written]
    return report, written
