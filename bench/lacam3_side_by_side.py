#!/usr/bin/env python3
"""LaCAM3 and catswarm on the same instances, one after the other in the same run (issue 10):
LaCAM3's first solution (`--no-star`) beside catswarm at separation 0.7 and 1.0 (moves 4).

    python3 bench/lacam3_side_by_side.py LACAM3_MAIN CATSWARM DATA_DIR [MAP:ROBOTS[:SCEN] ...]

LACAM3_MAIN is LaCAM3's `main` (Kei18/lacam3, built outside this repository with CMake in
Release mode), CATSWARM the release binary, DATA_DIR the MovingAI folder. Without instances it
runs the table of docs/benchmarks.md. Times are wall-clock to the first solution (LaCAM3's
`comp_time_initial_solution`; catswarm's offline seconds plus results.csv's `first_seconds`, the
search's time to its first plan), printed with their ratio to LaCAM3's, and catswarm's whole
instance (offline + online: the anytime refinement, following and verifying the plan).
"""
import csv
import os
import subprocess
import sys
import tempfile

DEFAULT = [
    "random-32-32-10:200", "random-32-32-10:400", "warehouse-10-20-10-2-1:500",
    "den312d:500", "Berlin_1_256:1000",
]


def lacam3(main, data, m, n, scen, out):
    subprocess.run([main, "-m", f"{data}/{m}.map", "-i", f"{data}/{m}-random-{scen}.scen",
                    "-N", str(n), "-t", "60", "--no-star", "-o", out],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    kv = dict(line.strip().split("=", 1) for line in open(out) if "=" in line)
    solved = kv.get("solved") == "1"
    return solved, int(kv["soc"]) if solved else None, int(kv["comp_time_initial_solution"]) / 1000


def catswarm(bin_, data, m, n, scen, sep, out):
    subprocess.run([bin_, "bench", "--map", m, "--robots", str(n), "--moves", "4",
                    "--separation", sep, "--scen", str(scen), "--data", data,
                    "--time-limit", "60", "--jobs", "1", "--out", out],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "results.csv"), newline="") as f:
        r = next(csv.DictReader(f))
    whole = float(r["offline_seconds"]) + float(r["online_seconds"])
    first = float(r["offline_seconds"]) + float(r["first_seconds"]) if r.get("first_seconds") else None
    soc = int(r["sum_of_costs"]) if r["status"] == "solved" else None
    return r["status"], r["reached"], soc, first, whole


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    main_, bin_, data = argv[1:4]
    rows = argv[4:] or DEFAULT
    print("| instance | LaCAM3 | catswarm, separation 0.7 | catswarm, separation 1.0 |")
    print("| --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for row in rows:
            parts = row.split(":")
            m, n, scen = parts[0], int(parts[1]), int(parts[2]) if len(parts) > 2 else 1
            ok, soc, t = lacam3(main_, data, m, n, scen, os.path.join(tmp, "l3.txt"))
            cells = [f"{t:.2f} s, SoC {soc:,}" if ok else f"not solved, {t:.2f} s"]
            for sep in ("0.7", "1.0"):
                status, reached, csoc, first, whole = catswarm(bin_, data, m, n, scen, sep,
                                                               os.path.join(tmp, sep))
                timing = f"whole {whole:.2f} s"
                if first is not None:
                    ratio = f" ({first / t:.2f}×)" if t > 0 else ""
                    timing = f"first {first:.2f} s{ratio}, " + timing
                if status == "solved":
                    cost = f"SoC {csoc:,}" + (f" ({csoc / soc:.3f}×)" if ok else "")
                    cells.append(f"{timing}, {cost}")
                else:
                    cells.append(f"{status} ({reached}), {timing}")
            print(f"| {m} × {n} (random-{scen}) | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
