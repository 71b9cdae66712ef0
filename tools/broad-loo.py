#!/usr/bin/env python3
"""Leave-one-out choice of one host-fusion parameter on BROAD trials.

For each trial, the value is chosen on the other trials and the trial is scored with that value; a
parameter is never chosen by the trial that reports it. NAME is an in-run calibration parameter
(--in-run), or accuracy.NAME for one of the stated heading accuracy (--accuracy). The choice is by
the lowest mean total RMSE on the other trials, or with --objective coverage by the mean distance
of heading_within_1sigma from 0.70 there.

    tools/broad-loo.py BUILD_BIN_DIR NAME V1,V2,... TRIAL.csv.gz... [--fixed NAME=VALUE ...]
                       [--also NAME=V1,V2,... ...] [--objective rmse|coverage]

--also adds a parameter chosen jointly with the first (every combination is run).
"""
import itertools
import json
import subprocess
import sys

COVERAGE_TARGET = 0.70


def option(setting):
    if setting.startswith("accuracy."):
        return ["--accuracy", setting[len("accuracy."):]]
    return ["--in-run", setting]


def run(eval_bin, trials, settings):
    args = [eval_bin, "broad", *trials, "--estimator", "host"]
    for s in settings:
        args += option(s)
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    rows = [json.loads(l) for l in out.splitlines() if l.strip()]
    return {r["trial"]: r for r in rows if r["trial"] != "mean"}


def main():
    argv = sys.argv[1:]
    objective = "rmse"
    if "--objective" in argv:
        i = argv.index("--objective")
        objective = argv[i + 1]
        del argv[i:i + 2]
    if len(argv) < 4 or objective not in ("rmse", "coverage"):
        sys.exit(__doc__)
    bin_dir = argv[0]
    dims = [(argv[1], [float(v) for v in argv[2].split(",")])]
    rest = argv[3:]
    flags = ("--fixed", "--also")
    fixed = [rest[i + 1] for i, a in enumerate(rest) if a == "--fixed"]
    for i, a in enumerate(rest):
        if a == "--also":
            n, vs = rest[i + 1].split("=", 1)
            dims.append((n, [float(v) for v in vs.split(",")]))
    trials = [a for i, a in enumerate(rest) if a not in flags and (i == 0 or rest[i - 1] not in flags)]
    name = "+".join(n for n, _ in dims)
    values = list(itertools.product(*(vs for _, vs in dims)))
    grid = {v: run(bin_dir + "/compass-eval", trials, fixed + [f"{n}={x}" for (n, _), x in zip(dims, v)])
            for v in values}
    names = sorted(next(iter(grid.values())).keys())

    def cost(r):
        if objective == "coverage":
            return abs(r["heading_within_1sigma"] - COVERAGE_TARGET)
        return r["total_rmse_deg"]

    label = lambda v: "/".join(f"{x:g}" for x in v)
    print(f"{name}: " + "  ".join(f"{label(v)}: {sum(cost(g[t]) for t in names) / len(names):.3f}"
                                 for v, g in grid.items()) + f"  (mean {objective} cost over all trials)")
    held = []
    for t in names:
        others = [u for u in names if u != t]
        best = min(values, key=lambda v: sum(cost(grid[v][u]) for u in others))
        r = grid[best][t]
        held.append(r)
        print(f"{t:45s} chosen {label(best):<10s} total {r['total_rmse_deg']:.3f} heading {r['heading_rmse_deg']:.3f} "
              f"within_1sigma {r['heading_within_1sigma']:.2f}")
    n = len(held)
    in_band = sum(1 for r in held if 0.55 <= r["heading_within_1sigma"] <= 0.85)
    print(f"{'leave-one-out mean':45s}            total {sum(r['total_rmse_deg'] for r in held) / n:.3f} "
          f"heading {sum(r['heading_rmse_deg'] for r in held) / n:.3f} "
          f"within_1sigma {sum(r['heading_within_1sigma'] for r in held) / n:.2f} "
          f"(|x - {COVERAGE_TARGET:.2f}| {sum(abs(r['heading_within_1sigma'] - COVERAGE_TARGET) for r in held) / n:.3f}, "
          f"{in_band} of {n} within 0.55..0.85)")


if __name__ == "__main__":
    main()
