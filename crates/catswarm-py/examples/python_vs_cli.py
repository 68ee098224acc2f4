"""The same run from Python and from the CLI, side by side (docs/benchmarks.md, "Python").

    python crates/catswarm-py/examples/python_vs_cli.py [--repeat 21] [--bin target/release/catswarm]

For each scenario, with and without figures: the CLI as a process (`catswarm run SCENARIO --out
DIR`, wall clock); in this Python process `Scenario.from_file` + `run` + `Run.save` (the same
work: read, offline, online, verify, write); and the same as a fresh `python -c` process (with
the interpreter's and NumPy's start). The median of --repeat runs each, interleaved, after one
warm-up. Both write the same files (the tests check it); the numbers say what the Python layer
costs on top of the core.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import catswarm

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "crates" / "catswarm-core" / "tests" / "data"


def median_seconds(fns, repeat):
    """The median wall time of each of `fns`, run in turn (interleaved, so that a busy machine
    slows each of them alike) after one warm-up each."""
    times = [[] for _ in fns]
    for fn in fns:
        fn()
    for _ in range(repeat):
        for fn, ts in zip(fns, times):
            t = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t)
    return [statistics.median(ts) for ts in times]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=21)
    ap.add_argument("--bin", default=str(ROOT / "target" / "release" / "catswarm"))
    args = ap.parse_args()
    out = Path(tempfile.mkdtemp())
    room = out / "room-100.toml"
    room.write_text(f'[workspace]\nmap = "{DATA / "random-32-32-10.map"}"\n[robots_from_scen]\n'
                    f'file = "{DATA / "random-32-32-10-random-1.scen"}"\ncount = 100\n')
    cases = [("paper (12 robots, 2 blocks)", ROOT / "scenarios" / "paper.toml"),
             ("random-32-32-10, 100 robots", room)]
    print(f"python {sys.version.split()[0]}, catswarm {args.bin}, median of {args.repeat}")
    print("| scenario | figures | CLI process | Python in-process | ratio | Python process | online phase (CLI / Python) |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    for label, path in cases:
        for figures in (False, True):
            flag = [] if figures else ["--no-figures"]

            def cli():
                subprocess.run([args.bin, "run", str(path), "--out", str(out / "cli"), *flag],
                               check=False, capture_output=True)

            runs = []

            def py():
                r = catswarm.run(catswarm.Scenario.from_file(path))
                r.save(out / "py", figures=figures)
                runs.append(r)

            code = ("import catswarm; catswarm.run(catswarm.Scenario.from_file(%r)).save(%r, figures=%r)"
                    % (str(path), str(out / "pyproc"), figures))

            def py_process():
                subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)

            c, p, q = median_seconds([cli, py, py_process], args.repeat)
            cli_online = json.loads((out / "cli" / "report.json").read_text())["summary"]["online_seconds"]
            print(f"| {label} | {'yes' if figures else 'no'} | {c * 1e3:.1f} ms | {p * 1e3:.1f} ms | "
                  f"{p / c:.2f} | {q * 1e3:.1f} ms | {cli_online * 1e3:.1f} / {statistics.median(r.summary['online_seconds'] for r in runs) * 1e3:.1f} ms |")
    [t] = median_seconds([lambda: subprocess.run([sys.executable, "-c", "import catswarm"], check=True)],
                         args.repeat)
    print(f"\n`python -c 'import catswarm'` (interpreter + numpy + the module): {t * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
