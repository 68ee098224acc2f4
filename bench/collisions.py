#!/usr/bin/env python3
"""Every robot-block collision of a run, explained or not (issue 9, item 6).

    python3 bench/collisions.py SCENARIO.toml OUTDIR [SCENARIO.toml OUTDIR ...]

For each run (a scenario and the folder `catswarm run` wrote), reads report.json: each
robot-moving-obstacle violation must come with a `cornered` entry for the same robot and step.
Each entry that says `surrounded` is checked from trajectories.csv and the map, apart from the
planner: from where the robot stood before the step, every move open to it (the 8 moves on free
cells, diagonals not past a blocked corner, and staying) comes within obstacle_clearance of a
block's motion over the step (closest approach of the moving point to the moving box). A
`crowded` entry had a clear move that other robots held: a planner's defect, counted apart.
Prints one line per run and the totals; exits 1 when a collision has no reason or a
`surrounded` claim is false.
"""

import csv
import json
import os
import sys
import tomllib


def box_distance(p0, p1, c0, c1, h):
    """Least distance over the step from the point moving p0->p1 to the box of half size h
    moving c0->c1 (convex in time: ternary search)."""

    def at(t):
        rx = (p0[0] - c0[0]) + t * ((p1[0] - p0[0]) - (c1[0] - c0[0]))
        ry = (p0[1] - c0[1]) + t * ((p1[1] - p0[1]) - (c1[1] - c0[1]))
        dx, dy = max(abs(rx) - h[0], 0.0), max(abs(ry) - h[1], 0.0)
        return (dx * dx + dy * dy) ** 0.5

    lo, hi = 0.0, 1.0
    for _ in range(100):
        a, b = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        if at(a) <= at(b):
            hi = b
        else:
            lo = a
    return min(at(0.0), at(1.0), at((lo + hi) / 2))


def read_map(path):
    with open(path) as f:
        lines = f.read().split("\n")
    h = int(next(l for l in lines if l.startswith("height")).split()[1])
    start = lines.index("map") + 1
    rows = lines[start : start + h]
    return lambda x, y: 0 <= y < len(rows) and 0 <= x < len(rows[y]) and rows[y][x] in ".GS"


def moves(free, x, y):
    out = [(x, y)]
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            if (dx, dy) == (0, 0) or not free(x + dx, y + dy):
                continue
            if dx and dy and not (free(x + dx, y) and free(x, y + dy)):
                continue
            out.append((x + dx, y + dy))
    return out


def check(scenario, outdir):
    with open(scenario, "rb") as f:
        sc = tomllib.load(f)
    base = os.path.dirname(os.path.abspath(scenario))
    free = read_map(os.path.join(base, sc["workspace"]["map"]))
    clear = sc.get("sim", {}).get("obstacle_clearance", 0.5)
    half = {b["name"]: (b["size"][0] / 2, b["size"][1] / 2) for b in sc.get("moving_obstacles", [])}
    with open(os.path.join(outdir, "report.json")) as f:
        rep = json.load(f)
    pos = {}
    with open(os.path.join(outdir, "trajectories.csv")) as f:
        for r in csv.DictReader(f):
            pos[(int(r["step"]), r["agent"])] = (float(r["x"]), float(r["y"]))
    reasons = {(c["step"], c["robot"]): c["reason"] for c in rep.get("cornered", [])}
    hits = [v for v in rep["violations"] if v["kind"] == "robot-moving-obstacle"]
    counts = {"collisions": len(hits), "surrounded": 0, "crowded": 0, "no reason": 0, "false": 0}
    for v in hits:
        robot = v["agents"][0]
        reason = reasons.get((v["step"], robot))
        if reason is None:
            counts["no reason"] += 1
        elif reason.startswith("crowded"):
            counts["crowded"] += 1
        else:
            counts["surrounded"] += 1
    for (step, robot), reason in reasons.items():
        if not reason.startswith("surrounded"):
            continue
        x, y = pos[(step - 1, robot)]
        x, y = round(x), round(y)
        open_move = None
        for q in moves(free, x, y):
            if all(
                box_distance((x, y), q, pos[(step - 1, b)], pos[(step, b)], h) >= clear
                for b, h in half.items()
            ):
                open_move = q
                break
        if open_move is not None:
            counts["false"] += 1
            print(f"  {outdir}: step {step} {robot}: says surrounded, but {open_move} is clear")
    return counts


def main(args):
    if len(args) < 2 or len(args) % 2:
        print(__doc__)
        return 2
    total = {}
    for sc, out in zip(args[::2], args[1::2]):
        c = check(sc, out)
        print(f"{out}: " + ", ".join(f"{k} {v}" for k, v in c.items()))
        for k, v in c.items():
            total[k] = total.get(k, 0) + v
    print("total: " + ", ".join(f"{k} {v}" for k, v in total.items()))
    return 1 if total.get("no reason") or total.get("false") else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
