#!/usr/bin/env python3
"""Leave-one-out choice of one host-fusion in-run parameter on BROAD trials.

For each trial, the value is chosen on the other trials (lowest mean total RMSE there) and the
trial is scored with that value; a parameter is never chosen by the trial that reports it.

    tools/broad-loo.py BUILD_BIN_DIR NAME V1,V2,... TRIAL.csv.gz... [--fixed NAME=VALUE ...]
"""
import json
import subprocess
import sys


def run(eval_bin, trials, settings):
    args = [eval_bin, "broad", *trials, "--estimator", "host"]
    for s in settings:
        args += ["--in-run", s]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    rows = [json.loads(l) for l in out.splitlines() if l.strip()]
    return {r["trial"]: r for r in rows if r["trial"] != "mean"}


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    bin_dir, name, values = sys.argv[1], sys.argv[2], [float(v) for v in sys.argv[3].split(",")]
    rest = sys.argv[4:]
    fixed = [rest[i + 1] for i, a in enumerate(rest) if a == "--fixed"]
    trials = [a for i, a in enumerate(rest) if a != "--fixed" and (i == 0 or rest[i - 1] != "--fixed")]
    grid = {v: run(bin_dir + "/compass-eval", trials, fixed + [f"{name}={v}"]) for v in values}
    names = sorted(next(iter(grid.values())).keys())
    print(f"{name}: " + "  ".join(f"{v:g}: {sum(g[t]['total_rmse_deg'] for t in names) / len(names):.3f}"
                                 for v, g in grid.items()) + "  (mean total over all trials)")
    held = []
    for t in names:
        others = [u for u in names if u != t]
        best = min(values, key=lambda v: sum(grid[v][u]["total_rmse_deg"] for u in others))
        r = grid[best][t]
        held.append(r)
        print(f"{t:45s} chosen {best:<6g} total {r['total_rmse_deg']:.3f} heading {r['heading_rmse_deg']:.3f} "
              f"within_1sigma {r['heading_within_1sigma']:.2f}")
    n = len(held)
    print(f"{'leave-one-out mean':45s}        total {sum(r['total_rmse_deg'] for r in held) / n:.3f} "
          f"heading {sum(r['heading_rmse_deg'] for r in held) / n:.3f} "
          f"within_1sigma {sum(r['heading_within_1sigma'] for r in held) / n:.2f}")


if __name__ == "__main__":
    main()
