"""susp's optimizers against pymoo's differential evolution at equal budgets.

    python susp-py/bench/optimizers.py [--budget N] [--seeds K] [--problems a,b,...]

Each problem is a `[tune]` design case: susp's `abc`, `de` and `cmaes` run it through
`susp.tune` (the library's search, `tune.evaluations = N`), and pymoo's DE (PyPI `pymoo`)
drives `susp.simulate` on the same decision vector (log10 of the eight gains, the boxes of
`[tune.bounds]`), objective (the sum over roads of each objective metric over passive's) and
constraints (`(m - b) / |b|` per road and constrained metric, divisor 1 for b = 0, <= 0), as a
user of the Python package would. Every run gets N evaluations; the table gives, per problem
and optimizer, the median and the range over the seeds of the best feasible objective (`inf`
when a run found no feasible point) and the CPU seconds of all its runs. The objective of each
of susp's results is recomputed with the pymoo side's function, so the two sides score alike
(the `check` column: the largest relative difference).

A measurement, not a test: it prints a Markdown table for docs/tuning.md.

    python susp-py/bench/optimizers.py --fronts [--budget N] [--seeds K] [--front-problems a,b]

compares the fronts instead (`front_main` below): susp's front optimizers (`moabc`, `nsga2`)
against pymoo's NSGA-II at equal budgets, by hypervolume.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np

import susp

REPO = Path(__file__).resolve().parents[2]

GAINS = ["c", "gamma", "mu", "k1", "k2", "kp", "ki", "kd"]

# the log10 boxes of configs/design-1khz.toml
BOUNDS = """
[tune.bounds]
c = { lo = 0.01, hi = 10.0, scale = "log" }
gamma = { lo = 1e-4, hi = 0.1, scale = "log" }
mu = { lo = 0.01, hi = 10.0, scale = "log" }
k1 = { lo = 0.01, hi = 100.0, scale = "log" }
k2 = { lo = 1e-7, hi = 0.1, scale = "log" }
kp = { lo = 1e-6, hi = 1e-1, scale = "log" }
ki = { lo = 1e-6, hi = 10.0, scale = "log" }
kd = { lo = 1e-9, hi = 1e-3, scale = "log" }
"""
LOG_BOUNDS = {
    "c": (0.01, 10.0),
    "gamma": (1e-4, 0.1),
    "mu": (0.01, 10.0),
    "k1": (0.01, 100.0),
    "k2": (1e-7, 0.1),
    "kp": (1e-6, 1e-1),
    "ki": (1e-6, 10.0),
    "kd": (1e-9, 1e-3),
}


def comfort(road: str) -> dict:
    """a_w on one road at 1 kHz, the rattle space and no lift-off as constraints."""
    text = f"""
[sim]
ts = 1e-3
[tune]
roads = ["{road}"]
[tune.objective]
weighted_rms_accel_m_s2 = 1.0
[tune.constraints]
peak_susp_defl_m = 0.08
tire_liftoff_fraction = 0.0
""" + BOUNDS
    return {
        "text": text,
        "roads": [road],
        "objective": {"weighted_rms_accel_m_s2": 1.0},
        "constraints": {"peak_susp_defl_m": 0.08, "tire_liftoff_fraction": 0.0},
    }


def design_nominal() -> dict:
    """configs/design-1khz.toml on its nominal plant (robust draws = 0, so that the pymoo side,
    which runs `susp.simulate`, scores the same problem): a_w + RMS tyre load on bump and
    random, three constraints on both roads."""
    text = (REPO / "configs" / "design-1khz.toml").read_text()
    text = text.replace("robust = { draws = 4,", "robust = { draws = 0,")
    return {
        "text": text,
        "roads": ["bump", "random"],
        "objective": {"weighted_rms_accel_m_s2": 1.0, "rms_tire_load_ratio": 1.0},
        "constraints": {
            "peak_susp_defl_m": 0.08,
            "tire_liftoff_fraction": 0.0,
            "valve_saturation_fraction": 0.05,
        },
    }


PROBLEMS = {
    "bump-comfort": lambda: comfort("bump"),
    "random-comfort": lambda: comfort("random"),
    "design-1khz-nominal": design_nominal,
}


class Scorer:
    """The objective and constraints of a problem at a vector of gains, by `susp.simulate`."""

    def __init__(self, problem: dict):
        self.p = problem
        self.passive = {
            road: susp.simulate(road=road, controller="passive", config=problem["text"]).metrics
            for road in problem["roads"]
        }

    def __call__(self, gains: dict) -> tuple[float, list[float]]:
        f, g = 0.0, []
        for road in self.p["roads"]:
            try:
                m = susp.simulate(
                    road=road, controller="fstsmc", config=self.p["text"], gains=gains
                ).metrics
            except susp.DivergenceError:
                return math.inf, [math.inf] * (len(self.p["constraints"]) * len(self.p["roads"]))
            for key, w in self.p["objective"].items():
                ref = self.passive[road][key]
                f += w * m[key] / (ref if ref != 0 else 1.0)
            for key, b in self.p["constraints"].items():
                g.append((m[key] - b) / (abs(b) if b != 0 else 1.0))
        return f, g


def run_susp(problem: dict, optimizer: str, budget: int, seed: int, scorer: Scorer):
    r = susp.tune(config=problem["text"], optimizer=optimizer, evaluations=budget, seed=seed)
    s = r.summary
    best = s["best_cost"] if s["feasible"] else math.inf
    f, _ = scorer(r.gains)
    check = abs(f - s["best_cost"]) / abs(s["best_cost"]) if s["feasible"] else 0.0
    assert s["evaluations"] == budget, s["evaluations"]
    return best, check


def run_pymoo(problem: dict, budget: int, seed: int, scorer: Scorer, pop: int):
    from pymoo.algorithms.soo.nonconvex.de import DE
    from pymoo.core.problem import ElementwiseProblem
    from pymoo.optimize import minimize

    lo = np.array([math.log10(LOG_BOUNDS[k][0]) for k in GAINS])
    hi = np.array([math.log10(LOG_BOUNDS[k][1]) for k in GAINS])
    n_constr = len(problem["constraints"]) * len(problem["roads"])
    big = 1e9

    class P(ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=8, n_obj=1, n_ieq_constr=n_constr, xl=lo, xu=hi)

        def _evaluate(self, x, out, *args, **kwargs):
            f, g = scorer({k: 10.0 ** v for k, v in zip(GAINS, x)})
            out["F"] = [f if math.isfinite(f) else big]
            out["G"] = [v if math.isfinite(v) else big for v in g]

    res = minimize(P(), DE(pop_size=pop), ("n_eval", budget), seed=seed, verbose=False)
    if res.F is None or res.CV is None or res.CV[0] > 0:
        return math.inf
    return float(res.F[0])


def fmt(values: list[float]) -> str:
    finite = [v for v in values if math.isfinite(v)]
    med = statistics.median(values) if values else math.inf
    lo, hi = min(values), max(values)
    text = f"{med:.4g} ({lo:.4g}-{hi:.4g})"
    if len(finite) < len(values):
        text += f", {len(values) - len(finite)} infeasible"
    return text


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=int, default=1050)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--pop", type=int, default=50, help="pymoo DE's pop_size")
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--methods", default="abc,de,cmaes,pymoo-de")
    ap.add_argument("--fronts", action="store_true", help="compare the front optimizers")
    ap.add_argument("--front-problems", default=",".join(FRONT_PROBLEMS))
    ap.add_argument("--front-methods", default="moabc,nsga2,pymoo-nsga2,pymoo-nsga2:50")
    ap.add_argument("--front-pop", type=int, default=100, help="pymoo NSGA-II's pop_size")
    args = ap.parse_args()
    if args.fronts:
        return front_main(args)
    print(f"budget {args.budget} evaluations, seeds 1..{args.seeds}, pymoo DE pop_size {args.pop}")
    print()
    print("| problem | optimizer | best objective: median (range) | CPU s (all seeds) | check |")
    print("|---|---|---|---:|---:|")
    for name in args.problems.split(","):
        problem = PROBLEMS[name]()
        scorer = Scorer(problem)
        for method in args.methods.split(","):
            start = time.process_time()
            values, checks = [], []
            for seed in range(1, args.seeds + 1):
                if method == "pymoo-de":
                    values.append(run_pymoo(problem, args.budget, seed, scorer, args.pop))
                else:
                    best, check = run_susp(problem, method, args.budget, seed, scorer)
                    values.append(best)
                    checks.append(check)
            cpu = time.process_time() - start
            check = f"{max(checks):.1e}" if checks else ""
            print(f"| {name} | {method} | {fmt(values)} | {cpu:.0f} | {check} |", flush=True)


# --- fronts ---------------------------------------------------------------------------------
#
# Each front problem is a `[tune]` design case with `[tune.pareto]` objectives. susp's front
# optimizers run it through the command line (`susp tune --pareto`, which the Python `tune`
# does not run), `[tune.pareto] optimizer = "moabc" | "nsga2"`, `--evaluations N`, one thread;
# pymoo's NSGA-II (PyPI `pymoo`, its defaults: SBX eta 15, p 0.9, polynomial mutation eta 20,
# pop_size --front-pop) drives `susp.simulate` on the same decision vector (log10 of the eight
# gains) with the same objectives (per objective metric, the sum over roads of the metric over
# passive's on that road, as `susp tune --pareto` scores them) and the same constraints
# (`(m - b) / |b|`, as above). The hypervolume of every front is computed here, with one
# reference point for every optimizer: passive's objective vector (1 per road in each
# objective), so it is the area of objective space the front takes that beats passive in both.
# The `check` column recomputes a susp front point with the pymoo side's function (largest
# relative difference).

PARETO_KEYS = ["weighted_rms_accel_m_s2", "rms_tire_load_ratio"]


def front_bump() -> dict:
    """The bump at Ts = 1 ms: a_w and RMS tyre load, peak deflection <= 0.08 m, no lift-off."""
    text = """
[sim]
ts = 1e-3
[tune]
roads = ["bump"]
[tune.constraints]
peak_susp_defl_m = 0.08
tire_liftoff_fraction = 0.0
""" + BOUNDS
    return {
        "text": text,
        "roads": ["bump"],
        "constraints": {"peak_susp_defl_m": 0.08, "tire_liftoff_fraction": 0.0},
    }


def front_design() -> dict:
    """configs/design-1khz.toml's front on its nominal plant (as design_nominal)."""
    p = design_nominal()
    return {"text": p["text"], "roads": p["roads"], "constraints": p["constraints"]}


FRONT_PROBLEMS = {
    "bump-front": front_bump,
    "design-1khz-front": front_design,
}


def hypervolume2(points, reference) -> float:
    """The exact 2-objective hypervolume (minimization) of `points` w.r.t. `reference`."""
    pts = sorted(
        (float(a), float(b))
        for a, b in points
        if a < reference[0] and b < reference[1]
    )
    # sweep: for each x interval between consecutive points, the lowest second objective so far
    area, best = 0.0, reference[1]
    for i, (a, b) in enumerate(pts):
        best = min(best, b)
        right = pts[i + 1][0] if i + 1 < len(pts) else reference[0]
        area += (right - a) * (reference[1] - best)
    return area


class FrontScorer:
    """The objectives and constraints of a front problem at a vector of gains, by
    `susp.simulate`."""

    def __init__(self, problem: dict):
        self.p = problem
        self.passive = {
            road: susp.simulate(road=road, controller="passive", config=problem["text"]).metrics
            for road in problem["roads"]
        }

    def __call__(self, gains: dict):
        f, g = [0.0] * len(PARETO_KEYS), []
        for road in self.p["roads"]:
            try:
                m = susp.simulate(
                    road=road, controller="fstsmc", config=self.p["text"], gains=gains
                ).metrics
            except susp.DivergenceError:
                n = len(self.p["constraints"]) * len(self.p["roads"])
                return [math.inf] * len(PARETO_KEYS), [math.inf] * n
            for i, key in enumerate(PARETO_KEYS):
                ref = self.passive[road][key]
                f[i] += m[key] / (ref if ref != 0 else 1.0)
            for key, b in self.p["constraints"].items():
                g.append((m[key] - b) / (abs(b) if b != 0 else 1.0))
        return f, g


def susp_binary() -> str:
    import os
    import shutil

    target = os.environ.get("CARGO_TARGET_DIR", str(REPO / "target"))
    built = Path(target) / "release" / "susp"
    return str(built) if built.exists() else (shutil.which("susp") or "susp")


def run_susp_front(problem: dict, optimizer: str, budget: int, seed: int, scorer, workdir: Path):
    import json
    import subprocess

    config = workdir / f"{optimizer}-{seed}.toml"
    config.write_text(problem["text"] + f'\n[tune.pareto]\noptimizer = "{optimizer}"\n')
    out = workdir / f"{optimizer}-{seed}"
    cmd = [
        susp_binary(), "tune", "--config", str(config), "--pareto", ",".join(PARETO_KEYS),
        "--evaluations", str(budget), "--seed", str(seed), "--threads", "1",
        "--out", str(out), "--json",
    ]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode not in (0, 1):
        raise RuntimeError(f"{' '.join(cmd)}: {done.stderr}")
    doc = json.loads(done.stdout)
    assert doc["evaluations"] == budget, doc["evaluations"]
    front = doc["front"]
    # recompute the first front point with the pymoo side's function
    import csv

    with open(out / "pareto.csv") as fh:
        row = next(csv.DictReader(fh))
    f, _ = scorer({k: float(row[k]) for k in GAINS})
    check = max(abs(a - b) / abs(b) for a, b in zip(f, front[0]))
    return front, doc["reference"], check


def run_pymoo_front(problem: dict, budget: int, seed: int, scorer, pop: int):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import ElementwiseProblem
    from pymoo.optimize import minimize

    lo = np.array([math.log10(LOG_BOUNDS[k][0]) for k in GAINS])
    hi = np.array([math.log10(LOG_BOUNDS[k][1]) for k in GAINS])
    n_constr = len(problem["constraints"]) * len(problem["roads"])
    big = 1e9

    class P(ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=8, n_obj=2, n_ieq_constr=n_constr, xl=lo, xu=hi)

        def _evaluate(self, x, out, *args, **kwargs):
            f, g = scorer({k: 10.0 ** v for k, v in zip(GAINS, x)})
            out["F"] = [v if math.isfinite(v) else big for v in f]
            out["G"] = [v if math.isfinite(v) else big for v in g]

    res = minimize(P(), NSGA2(pop_size=pop), ("n_eval", budget), seed=seed, verbose=False)
    if res.F is None or res.CV is None:
        return []
    return [list(f) for f, cv in zip(np.atleast_2d(res.F), np.atleast_1d(res.CV.ravel())) if cv <= 0]


def cpu_seconds() -> float:
    """CPU seconds of this process and of its finished children (the susp command lines)."""
    import resource

    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def front_main(args):
    import tempfile

    print(
        f"fronts: budget {args.budget} evaluations, seeds 1..{args.seeds}, "
        f"pymoo NSGA-II pop_size {args.front_pop}; hypervolume w.r.t. passive's objectives"
    )
    print()
    print("| problem | optimizer | hypervolume: median (range) | front points: median | CPU s (all seeds) | check |")
    print("|---|---|---|---:|---:|---:|")
    workdir = Path(tempfile.mkdtemp(prefix="susp-fronts-"))
    for name in args.front_problems.split(","):
        problem = FRONT_PROBLEMS[name]()
        scorer = FrontScorer(problem)
        reference = [float(len(problem["roads"]))] * len(PARETO_KEYS)
        for method in args.front_methods.split(","):
            start = cpu_seconds()
            values, sizes, checks = [], [], []
            for seed in range(1, args.seeds + 1):
                if method.startswith("pymoo-nsga2"):
                    # "pymoo-nsga2:50": pop_size 50 instead of --front-pop
                    pop = int(method.split(":")[1]) if ":" in method else args.front_pop
                    front = run_pymoo_front(problem, args.budget, seed, scorer, pop)
                else:
                    front, ref, check = run_susp_front(
                        problem, method, args.budget, seed, scorer, workdir
                    )
                    checks.append(check)
                    assert all(abs(a - b) < 1e-9 for a, b in zip(ref, reference)), ref
                values.append(hypervolume2(front, reference))
                sizes.append(len(front))
            cpu = cpu_seconds() - start
            med = statistics.median(values)
            check = f"{max(checks):.1e}" if checks else ""
            print(
                f"| {name} | {method} | {med:.4f} ({min(values):.4f}-{max(values):.4f}) "
                f"| {statistics.median(sizes):g} | {cpu:.0f} | {check} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
