"""Side-by-side speed figures: the working tree against a baseline revision, alternating A/B.

    .venv/bin/python bench/bench_vs.py [--baseline f895efb] [--rounds 3]
        [--figures idvd sitl plan compare campaign start demo demo-thesis]

The baseline is unpacked with ``git archive`` into a temporary directory and imported ahead of the
installed (editable) packages through ``PYTHONPATH``; the working tree runs the same probe the same
way. Each probe is a fresh process, the two trees take turns (A B, B A, A B, ...), and the table
prints each figure's median over the rounds and the speedup (baseline / tree for times, tree /
baseline for real-time factors). Machines differ 2-4x in speed and are noisy: only the ratios of
one run mean anything.

Figures (the probes use only APIs both trees have):

- ``idvd``: IDVD solve times from the default guess (cold, NLP built) on S1, S2 and S5, and the
  S1 warm re-solve of ``bench/bench_idvd.py`` (start 10 s along the plan, dock 1 m north).
- ``sitl``: the core SITL of S1 and S5 (plan and fly, no ROS), their real-time factors.
- ``plan``: ``auv-dock plan`` solve times: hp-LGR S1 (IPOPT's time over its meshes, the
  ``solve_time_s`` of the report) and IDVD S5 cold (``--repeat 5``); and the wall clock of the
  whole hp-LGR S1 call (its meshes' NLPs built inside, the IDVD guess, the evaluation).
- ``compare``: the wall clock of ``auv-dock compare --scenario s2`` (all four methods).
- ``campaign``: the wall clock of the 200-trial MC1 campaign on 2 worker processes
  (``auv-dock campaign --test mc1 --trials 200 --workers 2 --no-figures``), cluster start
  included.
- ``start``: IDVD's S5 NLP with its SQP built (``nlp_for``), and what the planner node builds
  before it plans (``IdvdGenerator.prepare``, f895efb's ``nlp_for(problem, fallback=True)``: also
  IPOPT for cold and warm starts), and the planner node's construction until it is configured
  and active, in a warm process, the compiled functions cached.
- ``demo``: ``auv-dock demo --scenario s5`` seed 0 (the whole graph in one process): real-time
  factor and replan latency (median, max). The baseline's s5 is the thesis's 40 s fix schedule
  (today's ``s5_thesis``); the tree's is realistic USBL (1 s pings, ~40x the fixes).
- ``demo-thesis``: the same on the 40 s schedule on both sides (the tree's ``s5_thesis``, the
  baseline's ``s5``): the graph's own speed, fix for fix.

With both ``sitl`` and ``demo``, the graph overhead (SITL S5 real-time factor / demo real-time
factor) is printed for each tree.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from collections import defaultdict
from io import BytesIO
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("auv_dock_guidance", "auv_dock_sim")

PROBE_PRELUDE = """
import json, statistics, sys, time
def med(f, n):
    out = []
    for _ in range(n):
        t = time.perf_counter(); r = f(); out.append(time.perf_counter() - t)
    return statistics.median(out), r
def command(name, *argv):
    # an auv-dock sub-command run in this process, through the register/run both trees have
    # (f895efb kept them all in auv_dock_sim.commands); returns its stdout
    import argparse, contextlib, importlib, io
    for package in ("auv_dock_guidance.commands", "auv_dock_sim.commands"):
        try:
            module = importlib.import_module(f"{package}.{name}")
            break
        except ModuleNotFoundError:
            continue
    parser = argparse.ArgumentParser()
    module.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args([name, *argv])
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = module.run(args)
    if status != 0:
        raise SystemExit(f"{name} {argv}: exit {status}: {out.getvalue()[-2000:]}")
    return out.getvalue()
def compiled_first(*names):
    # a tree with compiled NLP functions: have them in the cache before timing (no-op otherwise)
    from auv_dock_guidance.core.config import load_scenario
    from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
    from auv_dock_guidance.core.problem import DockingProblem
    gen = IdvdGenerator(IdvdSettings.load())
    for name in names:
        problem = DockingProblem.from_scenario(load_scenario(name))
        if hasattr(gen.nlp_for(problem), "wait_for_compilation"):  # the SQP's and IPOPT's
            gen.prepare(problem, wait_for_compilation=True)
"""

DEMO = """
import tempfile
from pathlib import Path
from auv_dock_sim.demo import demo_report, run_demo
compiled_first("s5", "s5_thesis" if Path("config/scenarios/s5_thesis.yaml").exists() else "s5")
with tempfile.TemporaryDirectory() as tmp:
    r = demo_report(run_demo({scenario}, Path(tmp), seed=0))
print(json.dumps({{
    "demo {label} real-time factor": r["real_time_factor"],
    "demo {label} replan latency median (ms)": r["replan_latency_ms"]["median"],
    "demo {label} replan latency max (ms)": r["replan_latency_ms"]["max"],
    "demo {label} plans": len(r["replan_latency_ms"]["all"]),
    "demo {label} docked": float(bool(r["docked"])),
}}))
"""

PROBES = {
    "idvd": """
sys.path.insert(0, "bench")  # the tree's own bench_idvd: its warm re-solve problem
from bench_idvd import moved
from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.problem import DockingProblem
out = {}
compiled_first("s1", "s2", "s5")
gen = IdvdGenerator(IdvdSettings.load())
for name in ("s1", "s2", "s5"):
    problem = DockingProblem.from_scenario(load_scenario(name))
    gen.solve(problem)
    t, plan = med(lambda: gen.solve(problem), 7)
    out[f"IDVD {name} cold (ms)"] = 1e3 * t
    if name == "s1":
        replan = moved(problem, plan)
        gen.solve(replan, warm_start=plan)
        t, _ = med(lambda: gen.solve(replan, warm_start=plan), 9)
        out["IDVD s1 warm (ms)"] = 1e3 * t
print(json.dumps(out))
""",
    "sitl": """
from auv_dock_guidance.core.config import load_scenario
from auv_dock_sim.core.sitl import run_sitl
compiled_first("s1", "s5")
out = {}
for name in ("s1", "s5"):
    rtf = []
    for _ in range(3):
        r = run_sitl(load_scenario(name), "idvd", seed=0)
        rtf.append(float(r.histories["t"][-1]) / r.wall_time_s)
    out[f"SITL {name} real-time factor"] = statistics.median(rtf)
print(json.dumps(out))
""",
    "start": """
from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.problem import DockingProblem
compiled_first("s5")  # and the process warm: imports done, the solver plug-ins loaded
problem = DockingProblem.from_scenario(load_scenario("s5"))
t, _ = med(lambda: IdvdGenerator(IdvdSettings.load()).nlp_for(problem), 3)
out = {"IDVD s5 NLP build (ms)": 1e3 * t}
# what the planner node builds at start: the NLP, its SQP and IPOPT for cold and warm starts
if hasattr(IdvdGenerator, "prepare"):
    prepare = lambda: IdvdGenerator(IdvdSettings.load()).prepare(problem)
else:  # f895efb: the planner node's constructor calls nlp_for(base, fallback=True)
    prepare = lambda: IdvdGenerator(IdvdSettings.load()).nlp_for(problem, fallback=True)
t, _ = med(prepare, 3)
out["planner prepare s5 (ms)"] = 1e3 * t
# the planner node itself (s5, the default scenario): constructed until configured and active
import rclpy
from rclpy.context import Context
from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode
starts = []
for _ in range(3):
    context = Context()
    rclpy.init(context=context)
    t = time.perf_counter()
    node = IdvdPlannerNode(context=context)
    starts.append(time.perf_counter() - t)
    node.destroy_node()
    rclpy.shutdown(context=context)
out["planner node start s5 (ms)"] = 1e3 * statistics.median(starts)
print(json.dumps(out))
""",
    "plan": """
compiled_first("s1", "s5")
t = time.perf_counter()
report = json.loads(command("plan", "--scenario", "s1", "--method", "lgr-hp", "--json"))
out = {"hp-LGR s1 plan solve (ms)": 1e3 * report["solve_time_s"],
       "hp-LGR s1 plan call wall (ms)": 1e3 * (time.perf_counter() - t)}
report = json.loads(command("plan", "--scenario", "s5", "--repeat", "5", "--json"))
out["IDVD s5 plan cold (ms)"] = 1e3 * report["solve_time_s"]
print(json.dumps(out))
""",
    "compare": """
compiled_first("s2")
t = time.perf_counter()
command("compare", "--scenario", "s2", "--json")
print(json.dumps({"compare s2 wall (s)": time.perf_counter() - t}))
""",
    # the 200-trial MC1 campaign on 2 worker processes, their start included
    "campaign": """
import tempfile
compiled_first("s1")
with tempfile.TemporaryDirectory() as out:
    t = time.perf_counter()
    command("campaign", "--test", "mc1", "--trials", "200", "--workers", "2", "--out", out,
            "--no-figures", "--json")
    print(json.dumps({"MC1 200 trials, 2 workers (s)": time.perf_counter() - t}))
""",
    "demo": DEMO.format(label="s5", scenario='"s5"'),
    # the thesis's 40 s fix schedule on both sides: the tree's s5_thesis, the baseline's s5
    "demo-thesis": DEMO.format(
        label="40 s fixes",
        scenario='"s5_thesis" if Path("config/scenarios/s5_thesis.yaml").exists() else "s5"',
    ),
}
#: figures where larger is better (the others are times or counts)
LARGER_IS_BETTER = ("real-time factor",)


def unpack(revision: str, into: Path) -> Path:
    """The tree of ``revision`` (``git archive``) under ``into``."""
    archive = subprocess.run(
        ["git", "-C", str(REPO), "archive", "--format=tar", revision],
        check=True,
        capture_output=True,
    ).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into


def probe(tree: Path, figure: str, domain_id: int) -> dict[str, float]:
    """Run one probe in a fresh interpreter with ``tree``'s packages first on the path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(str(tree / p) for p in PACKAGES)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("AUV_DOCK_CONFIG_DIR", None)  # each tree reads its own config/
    done = subprocess.run(
        [sys.executable, "-c", PROBE_PRELUDE + PROBES[figure]],
        env=env,
        cwd=tree,
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        raise RuntimeError(f"probe {figure} failed in {tree}:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", default="f895efb", help="git revision (default f895efb)")
    parser.add_argument("--rounds", type=int, default=3, help="A/B rounds (default 3)")
    parser.add_argument(
        "--figures", nargs="+", choices=sorted(PROBES), default=["idvd", "sitl", "demo"]
    )
    parser.add_argument("--domain-id", type=int, default=77, help="ROS_DOMAIN_ID of the demos")
    args = parser.parse_args()
    if args.rounds < 1:
        parser.error("--rounds must be >= 1")
    results: dict[str, dict[str, list[float]]] = {
        "baseline": defaultdict(list),
        "tree": defaultdict(list),
    }
    with tempfile.TemporaryDirectory(prefix="bench_vs_") as tmp:
        trees = {"baseline": unpack(args.baseline, Path(tmp)), "tree": REPO}
        for k in range(args.rounds):
            order = ("baseline", "tree") if k % 2 == 0 else ("tree", "baseline")
            for figure in args.figures:
                for side in order:
                    for name, value in probe(trees[side], figure, args.domain_id).items():
                        results[side][name].append(value)
            print(f"round {k + 1}/{args.rounds} done", file=sys.stderr, flush=True)
    print(f"baseline {args.baseline} vs working tree, medians of {args.rounds} A/B rounds")
    print(f"{'figure':40s} {'baseline':>10s} {'tree':>10s} {'speedup':>8s}")
    medians = {side: {n: statistics.median(v) for n, v in r.items()} for side, r in results.items()}
    for name, base in medians["baseline"].items():
        tree = medians["tree"].get(name, float("nan"))
        if name.endswith(("plans", "docked")):
            ratio = ""
        elif any(s in name for s in LARGER_IS_BETTER):
            ratio = f"{tree / base:7.2f}x"
        else:
            ratio = f"{base / tree:7.2f}x"
        print(f"{name:40s} {base:10.2f} {tree:10.2f} {ratio:>8s}")
    sitl, demo = "SITL s5 real-time factor", "demo s5 real-time factor"
    for side in ("baseline", "tree"):
        m = medians[side]
        if sitl in m and demo in m:
            print(
                f"graph overhead ({side}): SITL / demo real-time factor = {m[sitl] / m[demo]:.1f}"
            )


if __name__ == "__main__":
    main()
