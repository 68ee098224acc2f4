#!/usr/bin/env python3
"""Writes docs/paper.md: the paper's Table 1 beside catswarm's `method = "paper"` (Algorithm 4
as written) and `method = "catswarm"` on scenarios/paper.toml, and a seed sweep of the paper's
method with each of catswarm's departures alone.

    cargo build --release && python3 bench/paper_table.py target/release/catswarm > docs/paper.md
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER = open(os.path.join(ROOT, "scenarios", "paper.toml")).read()
# Table 1 of the paper: path length in points before and after path following.
TABLE1 = {"R1": (82, 83), "R2": (38, 39), "R3": (58, 60), "R4": (6, 6), "R5": (15, 15),
          "R6": (65, 65), "R7": (11, 10), "R8": (13, 13), "R9": (18, 20), "R10": (29, 31),
          "R11": (70, 74), "R12": (64, 66)}
VARIANTS = [
    ("paper, as written", "paper", []),
    ("paper + `count = \"moving\"`", "paper", ['count = "moving"']),
    ("paper + `spc = true`", "paper", ["spc = true"]),
    ("paper + `fitness = \"length\"`", "paper", ['fitness = "length"']),
    ("paper + all three", "paper", ['count = "moving"', "spc = true", 'fitness = "length"']),
    ("reactive (all three + catswarm's additions but the joint plan)", "reactive", []),
    ("catswarm (default)", "catswarm", []),
]
SEEDS = range(1, 21)
TIMING_RUNS = 7


def scenario(method, csa, tmp):
    text = PAPER.replace("[sim]\n", f'[sim]\nmethod = "{method}"\n', 1)
    text = text.replace("[csa]\n", "[csa]\n" + "".join(c + "\n" for c in csa), 1)
    path = os.path.join(tmp, f"{method}-{len(csa)}-{abs(hash(tuple(csa)))}.toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def run(binary, path, out, seed=None, reproducible=True):
    cmd = [binary, "run", path, "--out", out, "--no-figures"]
    if reproducible:
        cmd.append("--reproducible")
    if seed is not None:
        cmd += ["--seed", str(seed)]
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)


def main():
    binary = sys.argv[1]
    tmp = tempfile.mkdtemp()
    out = os.path.join(tmp, "out")
    print("# The paper's Table 1, side by side\n")
    print("Made by `python3 bench/paper_table.py target/release/catswarm > docs/paper.md` on "
          "scenarios/paper.toml (seed 1 unless a sweep says otherwise). The paper's numbers are "
          "from its Table 1 and section IV (MATLAB R2010b, Intel i5-2430M at 2.4 GHz); ours from "
          "this machine (2 cores, shared with other jobs while measured: the times are upper bounds), medians of %d runs.\n" % TIMING_RUNS)
    print("- **before**: points of the offline path (Algorithm 1: APF, and A* + B-spline from SS "
          "where the APF stalled), resampled at one cell; the paper's path points lie closer "
          "together (its R1 has 82 points for about 13 cells of way), so the counts compare "
          "between robots and methods, not with the paper's absolute values.")
    print("- **after**: points of the path actually driven (`online_points`; waiting adds none). "
          "In the paper it is the offline path plus the detours of seek mode, so after ≥ before "
          "but for R7. In our modes a seek step replans from the copy onto the grid's shortest "
          "path (step 6.6), so after can be *shorter* than before: the offline path keeps the "
          "APF's curve and the B-spline's, the replanned one runs straight.")
    print("- a robot that never arrives drives until `max_steps` (2,000): its after is ~2,000.\n")
    runs = {}
    for label, method in [("paper", "paper"), ("catswarm", "catswarm")]:
        path = scenario(method, [], tmp)
        runs[label] = run(binary, path, out + label)
        times = [run(binary, path, out + label + "t", reproducible=False)["summary"]
                 for _ in range(TIMING_RUNS)]
        runs[label]["times"] = {k: statistics.median(t[k] for t in times)
                               for k in ("offline_seconds", "online_seconds", "seek_seconds")}
    print("| robot | start | goal | paper before | paper after | `paper` before | `paper` after "
          "| `paper` arrived | `catswarm` after | `catswarm` arrived | local minimum | "
          "`paper` seek / track / wait | `catswarm` seek / track / wait |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | --- |")
    p, c = runs["paper"]["robots"], runs["catswarm"]["robots"]
    for a, b in zip(p, c):
        t = TABLE1[a["name"]]
        fmt = lambda r: f"{r['seek_steps']} / {r['track_steps']} / {r['wait_steps']}"
        arr = lambda r: str(r["arrival_step"]) if r["reached"] else "no"
        print(f"| {a['name']} | {a['start']} | {a['goal']} | {t[0]} | {t[1]} | "
              f"{a['offline_points']} | {a['online_points']} | {arr(a)} | {b['online_points']} | "
              f"{arr(b)} | {'yes' if a['local_minimum'] else 'no'} | {fmt(a)} | {fmt(b)} |")
    print()
    print("| | paper (MATLAB) | `method = \"paper\"` | `method = \"catswarm\"` |")
    print("| --- | ---: | ---: | ---: |")
    for label, key, paper in [("offline phase, 12 robots", "offline_seconds", "0.935 s"),
                              ("seek mode", "seek_seconds", "1.3082 s"),
                              ("online phase", "online_seconds", "–")]:
        vals = [f"{runs[m]['times'][key] * 1000:.2f} ms" for m in ("paper", "catswarm")]
        print(f"| {label} | {paper} | {vals[0]} | {vals[1]} |")
    for m in ("paper", "catswarm"):
        s = runs[m]["summary"]
        print(f"\n`{m}`: {s['reached']}/12 home, {s['collisions']} violations, "
              f"{s['local_minima']} local minima, {s['seek_decisions']} seek decisions, "
              f"{s['steps']} steps, makespan {s['makespan'] if s['makespan'] is not None else '–'}, "
              f"SoC {s['sum_of_costs']}.", end="")
    print("\n\nThe paper claims every robot reached its goal without collision. Its method run "
          "exactly never collides either (the contract's safety test still guards every move), "
          "but it does not finish: the last robots moving are all in seek mode (eq. 10 counts the "
          "robots at home too), seek copies lie a whole cell away and, without SPC, staying is no "
          "candidate, so a robot whose goal is less than a cell off flips between two copies for "
          "good.\n")
    print("## Seeds 1–20: the paper's method, each departure alone, and ours\n")
    print("| variant | finish (every robot home, no violation) | robots home: median (min) | "
          "violations | makespan, median of the finished | SoC, median of the finished |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for label, method, csa in VARIANTS:
        path = scenario(method, csa, tmp)
        rs = [run(binary, path, out + "s", seed=s)["summary"] for s in SEEDS]
        fin = [r for r in rs if r["reached"] == r["robots"] and r["collisions"] == 0]
        med = lambda k: statistics.median(r[k] for r in fin) if fin else "–"
        print(f"| {label} | {len(fin)}/{len(rs)} | {statistics.median(r['reached'] for r in rs)} "
              f"({min(r['reached'] for r in rs)}) | {sum(r['collisions'] for r in rs)} | "
              f"{med('makespan')} | {med('sum_of_costs')} |")
    print("\nWhat each departure buys: counting only the robots still moving in eq. 10 is the one "
          "that lets the paper's method finish; SPC alone or the length fitness alone does not. "
          "On this small scenario the paper's method with that one change finishes every seed "
          "with a lower makespan and SoC than catswarm's full method: SPC and the length fitness "
          "make robots wait or take the geometrically shorter way where the paper's would press "
          "on, and catswarm's additions beyond the paper (foresight, escape, pushes, back-off, "
          "joint replans) are not needed here. They are what crowded maps, corridors and moving "
          "blocks need (the corridor test in tests/online.rs; docs/benchmarks.md).")

main()
