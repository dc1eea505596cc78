"""Figures of Monte Carlo campaigns, after thesis Figs 4.44-4.46 and 5.38-5.40.

``summary.png``: the thesis's four panels, (a) final position error, (b) final heading error,
(c) ES (J for a non-energy objective), (d) solve time, as bars of the mean with the standard
deviation as a vertical line, grouped by test, one bar per method; tolerances dashed; solve times
on a log axis when the methods are orders of magnitude apart (as in Figs 4.44-4.46).
``<test>_<method>_trials.png``: per-trial histograms of the same metrics, docked trials and
failures stacked in different colours, and position vs heading error per trial with the failures
marked (x) and the (3-52) tolerance box.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_summary", "plot_trials"]

_PANELS = (
    ("position_error_m", "(a) final position error [m]", "position_m"),
    ("heading_error_deg", "(b) final heading error [deg]", "heading_deg"),
    ("es_percent", "(c) energy saving ES [%]", None),
    ("solve_time_s", "(d) solve time [s]", None),
)
_OK, _FAIL = "tab:blue", "tab:red"


def _metric(summary: dict[str, Any], key: str) -> str:
    """ES when the campaign has it, else J (minimum-time scenarios have no ES)."""
    return key if key != "es_percent" or summary["es_percent"]["n"] else "J"


def plot_summary(summaries: Sequence[dict[str, Any]], path: Path) -> Path:
    """Bars (mean) with std lines of each campaign in ``summaries`` (:func:`.report.summarize`);
    returns ``path``."""
    tests = sorted({s["test"] for s in summaries})
    methods = sorted({s["method"] for s in summaries})
    width = 0.8 / max(1, len(methods))
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8), constrained_layout=True)
    for ax, (key, title, tol_key) in zip(axes, _PANELS):
        label = title
        for j, method in enumerate(methods):
            xs, means, stds = [], [], []
            for i, test in enumerate(tests):
                s = next(
                    (s for s in summaries if s["test"] == test and s["method"] == method), None
                )
                if s is None:
                    continue
                m = s[_metric(s, key)]
                if m["mean"] is None:
                    continue
                if key == "es_percent" and _metric(s, key) == "J":
                    label = "(c) cost J"
                xs.append(i + (j - (len(methods) - 1) / 2) * width)
                means.append(m["mean"])
                stds.append(m["std"] or 0.0)
            ax.bar(xs, means, width * 0.9, label=method, color=f"C{j}", alpha=0.8)
            ax.errorbar(xs, means, yerr=stds, fmt="none", ecolor="black", capsize=3)
        if tol_key is not None:
            tol = next((s["tolerances"][tol_key] for s in summaries if s.get("tolerances")), None)
            if tol is not None:
                ax.axhline(tol, color=_FAIL, linestyle="--", linewidth=1, label="tolerance")
        spread = [s[key]["mean"] for s in summaries if key == "solve_time_s" and s[key]["mean"]]
        if spread and max(spread) > 30.0 * min(spread):  # methods orders of magnitude apart
            ax.set_yscale("log")
        ax.set_xticks(range(len(tests)), tests)
        ax.set_title(label, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(
        "Monte Carlo campaigns: mean (bars) and standard deviation (lines); "
        + ", ".join(
            f"{s['test']}/{s['method']}: {s['docked']}/{s['trials']} docked" for s in summaries
        ),
        fontsize=9,
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _values(records: Sequence[dict[str, Any]], key: str, docked: bool) -> list[float]:
    return [r[key] for r in records if bool(r.get("docked")) == docked and r.get(key) is not None]


def plot_trials(records: Sequence[dict[str, Any]], summary: dict[str, Any], path: Path) -> Path:
    """Per-trial histograms (docked / failures stacked) and the error scatter of one campaign;
    returns ``path``."""
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5), constrained_layout=True)
    flat = axes.ravel()
    tol = summary.get("tolerances") or {}
    es_key = _metric(summary, "es_percent")
    panels = [
        _PANELS[0],
        _PANELS[1],
        (es_key, _PANELS[2][1] if es_key == "es_percent" else "(c) cost J", None),
        _PANELS[3],
        ("J", "(e) cost J", None)
        if es_key != "J"
        else ("trial_wall_time_s", "(e) trial wall time [s]", None),
    ]
    for ax, (key, title, tol_key) in zip(flat, panels):
        ok, bad = _values(records, key, True), _values(records, key, False)
        if ok or bad:
            ax.hist(
                [ok, bad],
                bins=25,
                stacked=True,
                color=[_OK, _FAIL],
                label=[f"docked ({len(ok)})", f"not docked ({len(bad)})"],
            )
        if tol_key is not None and tol_key in tol:
            ax.axvline(tol[tol_key], color=_FAIL, linestyle="--", linewidth=1, label="tolerance")
        ax.set_title(title, fontsize=10)
        ax.set_ylabel("trials")
        ax.grid(alpha=0.3)
    flat[0].legend(fontsize=8)
    ax = flat[5]
    for docked, colour, marker, name in (
        (True, _OK, "o", "docked"),
        (False, _FAIL, "x", "not docked"),
    ):
        pts = [
            (r["position_error_m"], r["heading_error_deg"])
            for r in records
            if bool(r.get("docked")) == docked and r.get("position_error_m") is not None
        ]
        if pts:
            p = np.array(pts)
            ax.scatter(
                p[:, 0],
                p[:, 1],
                s=14 if docked else 40,
                c=colour,
                marker=marker,
                label=f"{name} ({len(pts)})",
            )
    if "position_m" in tol and "heading_deg" in tol:
        ax.plot(
            [0, tol["position_m"], tol["position_m"]],
            [tol["heading_deg"]] * 2 + [0],
            color=_FAIL,
            linestyle="--",
            linewidth=1,
            label="tolerance (3-52)",
        )
    ax.set_xlabel("position error [m]")
    ax.set_ylabel("heading error [deg]")
    ax.set_title("(f) arrival errors per trial", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    raised = summary.get("errors", 0)
    fig.suptitle(
        f"{summary['test']} / {summary['method']} on {summary['scenario']}: "
        f"{summary['docked']}/{summary['trials']} docked"
        + (f", {raised} raised (no errors to plot)" if raised else ""),
        fontsize=11,
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
