#!/usr/bin/env python3
"""catswarm's results.csv beside LaCAM3's reference file (issue 10): one row per instance and
separation, SoC as a ratio of LaCAM3's first solution, and the medians.

    python3 bench/compare_lacam3.py RESULTS.csv REFERENCE.csv [--separation 0.7]

Times are not compared here: the reference file's were measured on another day; measure LaCAM3
in the same run for times (docs/benchmarks.md says how).
"""
import csv
import statistics
import sys


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    ours, ref_path = argv[1], argv[2]
    only = argv[argv.index("--separation") + 1] if "--separation" in argv else None
    ref = {}
    with open(ref_path, newline="") as f:
        for r in csv.DictReader(f):
            ref[(r["map"], r["scen"], r["agents"])] = r
    rows = {}
    with open(ours, newline="") as f:
        for r in csv.DictReader(f):
            if r["blocks"] != "0" or r["moves"] != "4":
                continue
            if only and float(r["separation"]) != float(only):
                continue
            key = (r["map"], r["scen"], r["robots"])
            if key in ref:
                rows.setdefault(f'{float(r["separation"]):.1f}', []).append((key, r))
    for sep in sorted(rows):
        ratios, solved, total = [], 0, 0
        print(f"\n## separation {sep}\n")
        print("| map | scen | robots | status | SoC | LaCAM3 SoC | ratio | online s |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for key, r in rows[sep]:
            total += 1
            base = ref[key]
            ratio = ""
            if r["status"] == "solved":
                solved += 1
                x = int(r["sum_of_costs"]) / int(base["soc"])
                ratios.append(x)
                ratio = f"{x:.3f}"
            print(f"| {key[0]} | {key[1]} | {key[2]} | {r['status']} ({r['reached']}) | "
                  f"{r['sum_of_costs']} | {base['soc']} | {ratio} | {r['online_seconds']} |")
        med = f"{statistics.median(ratios):.3f}" if ratios else "-"
        worst = f"{max(ratios):.3f}" if ratios else "-"
        print(f"\nseparation {sep}: {solved}/{total} solved; SoC / LaCAM3 median {med}, worst {worst}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
