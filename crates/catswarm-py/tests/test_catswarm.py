"""catswarm from Python against the command line: same seed, same files; bad input; arrays.

The CLI binary is $CATSWARM_BIN, else target/release/catswarm at the repository root (.ci/run
builds it before these tests run).
"""

import json
import os
import signal
import subprocess
import threading
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

import catswarm

ROOT = Path(__file__).resolve().parents[3]
PAPER = ROOT / "scenarios" / "paper.toml"
DATA = ROOT / "crates" / "catswarm-core" / "tests" / "data"


@pytest.fixture(scope="session")
def cli():
    binary = Path(os.environ.get("CATSWARM_BIN", ROOT / "target" / "release" / "catswarm"))
    assert binary.is_file(), f"{binary}: build it with `cargo build --release` (or set CATSWARM_BIN)"
    return binary


def catswarm_cli(cli, *args, cwd=None):
    return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, cwd=cwd)


def files(d):
    return {p.name: p.read_bytes() for p in sorted(Path(d).iterdir())}


# ---- same seed, same result ------------------------------------------------------------------


@pytest.mark.parametrize("seed", [1, 5])
def test_a_run_writes_the_cli_files_byte_for_byte(cli, tmp_path, seed):
    out = catswarm_cli(cli, "run", PAPER, "--seed", seed, "--out", tmp_path / "cli",
                       "--reproducible", "--no-figures")
    assert out.returncode in (0, 1), out.stderr
    run = catswarm.run(catswarm.Scenario.from_file(PAPER), seed=seed)
    written = run.save(tmp_path / "py", figures=False, reproducible=True)
    assert sorted(Path(p).name for p in written) == ["report.json", "trajectories.csv"]
    assert files(tmp_path / "py") == files(tmp_path / "cli")
    assert run.report(reproducible=True) == json.loads((tmp_path / "cli" / "report.json").read_text())


def test_positions_are_the_rows_of_trajectories_csv(cli, tmp_path):
    catswarm_cli(cli, "run", PAPER, "--out", tmp_path, "--no-figures")
    sc = catswarm.Scenario.from_file(PAPER)
    run = catswarm.run(sc)
    rows = [line.split(",") for line in (tmp_path / "trajectories.csv").read_text().splitlines()[1:]]
    robots = [r for r in rows if r[2] == "robot"]
    want = np.array([[float(r[3]), float(r[4])] for r in robots]).reshape(run.steps + 1, len(sc.robots), 2)
    np.testing.assert_array_equal(run.positions, want)
    assert run.modes.tolist() == np.array([r[5] for r in robots]).reshape(run.steps + 1, -1).tolist()
    blocks = [r for r in rows if r[2] == "obstacle"]
    want = np.array([[float(r[3]), float(r[4])] for r in blocks]).reshape(run.steps + 1, len(sc.blocks), 2)
    np.testing.assert_array_equal(run.obstacles, want)


def test_a_map_run_matches_the_cli_with_its_solution_txt(cli, tmp_path):
    toml = (f'name = "empty-8-8-5"\nseed = 1\n[workspace]\nmap = "{DATA / "empty-8-8.map"}"\n'
            f'[robots_from_scen]\nfile = "{DATA / "empty-8-8-random-1.scen"}"\ncount = 5\n'
            '[sim]\nmoves = 4\nrobot_separation = 0.7\n')
    (tmp_path / "s.toml").write_text(toml)
    out = catswarm_cli(cli, "run", tmp_path / "s.toml", "--out", tmp_path / "cli", "--reproducible",
                       "--no-figures")
    assert out.returncode == 0, out.stderr
    sc = catswarm.Scenario.from_movingai(DATA / "empty-8-8.map", DATA / "empty-8-8-random-1.scen", 5,
                                         moves=4, separation=0.7)
    run = catswarm.run(sc)
    run.save(tmp_path / "py", figures=False, reproducible=True)
    py, want = files(tmp_path / "py"), files(tmp_path / "cli")
    assert "solution.txt" in want
    assert py == want
    lines = want["solution.txt"].decode().splitlines()
    assert len(lines) == run.steps + 1
    cells = [[tuple(map(int, t.split(","))) for t in line.split(":")[1].strip("(),").split("),(")]
             for line in lines]
    np.testing.assert_array_equal(np.array(cells, dtype=float), run.positions)
    verify = catswarm_cli(cli, "verify", tmp_path / "s.toml", tmp_path / "py" / "solution.txt")
    assert verify.returncode == 0, verify.stdout + verify.stderr


def test_save_with_figures_writes_what_catswarm_run_writes(cli, tmp_path):
    catswarm_cli(cli, "run", PAPER, "--out", tmp_path / "cli", "--reproducible")
    catswarm.run(catswarm.Scenario.from_file(PAPER)).save(tmp_path / "py", reproducible=True)
    py, want = files(tmp_path / "py"), files(tmp_path / "cli")
    assert set(want) >= {"paths.svg", "field.svg", "replay.gif", "replay.html"}
    assert py == want


def test_from_dict_and_from_toml_give_the_file_s_run():
    text = PAPER.read_text()
    want = catswarm.run(catswarm.Scenario.from_file(PAPER)).report(reproducible=True)
    for sc in (catswarm.Scenario.from_toml(text), catswarm.Scenario.from_dict(tomllib.loads(text))):
        assert sc.name == "paper-12"
        assert catswarm.run(sc).report(reproducible=True) == want


# ---- bad input -------------------------------------------------------------------------------


def test_a_bad_file_raises_scenario_error_with_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER.read_text().replace("start = [4.0, 12.5]", "start = [4.0, -12.5]", 1))
    out = catswarm_cli(cli, "run", bad, "--out", tmp_path / "out")
    assert out.returncode == 2
    with pytest.raises(catswarm.ScenarioError) as e:
        catswarm.Scenario.from_file(bad)
    assert out.stderr.strip() == f"catswarm: error: {e.value}"
    assert str(bad) in str(e.value) and "R1" in str(e.value)
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize("load, needles", [
    (lambda: catswarm.Scenario.from_toml("[workspace]\nwidth = -1.0\nheight = 5.0\n"),
     ["<toml>:2:", "workspace.width"]),
    (lambda: catswarm.Scenario.from_dict({"workspace": {"width": 5.0, "height": 5.0}, "colour": 1}),
     ["<dict>", "colour"]),
    (lambda: catswarm.Scenario.from_file("no/such/file.toml"), ["no/such/file.toml", "cannot read"]),
    (lambda: catswarm.Scenario.from_movingai(DATA / "empty-8-8.map", DATA / "nope.scen", 3),
     ["nope.scen"]),
    (lambda: catswarm.Scenario.from_movingai(DATA / "empty-8-8.map", DATA / "empty-8-8-random-1.scen",
                                             5, blocks=60), ["blocks"]),
])
def test_bad_input_raises_scenario_error_naming_what_is_wrong(load, needles):
    with pytest.raises(catswarm.ScenarioError) as e:
        load()
    for n in needles:
        assert n in str(e.value), str(e.value)


# ---- arrays and the rest of the API ----------------------------------------------------------


def test_arrays_have_the_documented_shapes_and_are_shared_read_only():
    sc = catswarm.Scenario.from_file(PAPER)
    run = catswarm.run(sc)
    n, t = len(sc.robots), run.steps + 1
    p = run.positions
    assert (p.shape, p.dtype) == ((t, n, 2), np.float64)
    assert run.positions is p and not p.flags.writeable
    assert run.obstacles.shape == (t, len(sc.blocks), 2) == (t, 2, 2)
    assert run.modes.shape == (t, n)
    assert set(run.modes[0]) == {"start"}
    assert set(run.modes.ravel()) <= {"start", "path", "seek", "track", "wait", "arrived"}
    report = run.report()
    np.testing.assert_array_equal(p[0], [r["start"] for r in report["robots"]])
    assert run.summary == report["summary"]
    assert run.summary["steps"] == run.steps
    assert run.verify() == report["violations"] == []


def test_a_map_run_with_blocks_has_their_tracks():
    sc = catswarm.Scenario.from_movingai(DATA / "empty-8-8.map", DATA / "empty-8-8-random-1.scen", 3,
                                         blocks=2, seed=4)
    assert sc.blocks == ["M1", "M2"] and sc.seed == 4
    run = catswarm.run(sc)
    assert run.obstacles.shape == (run.steps + 1, 2, 2)
    assert np.all(np.abs(np.diff(run.obstacles, axis=0)) <= 1.0 + 1e-9), "blocks move a cell a step"


def test_plan_gives_the_offline_paths_of_catswarm_plan(cli, tmp_path):
    catswarm_cli(cli, "plan", PAPER, "--out", tmp_path)
    want = json.loads((tmp_path / "report.json").read_text())["robots"]
    paths = catswarm.plan(catswarm.Scenario.from_file(PAPER))
    assert len(paths) == len(want) == 12
    for got, r in zip(paths, want):
        assert got.dtype == np.float64 and got.shape == (len(r["offline_path"]), 2)
        np.testing.assert_allclose(got, r["offline_path"], atol=1e-9)


def test_repr_html_is_the_replay_page_in_a_frame():
    html = catswarm.run(catswarm.Scenario.from_file(PAPER))._repr_html_()
    assert html.startswith("<iframe srcdoc=") and "<canvas" in html and "paper-12" in html


def long_scenario():
    """Seconds of online phase: the paper's method cannot clear a crowded room, and a block that
    keeps moving keeps the run from ending as settled."""
    return catswarm.Scenario.from_toml(
        '[workspace]\nmap = "room-32-32-4.map"\n[robots_from_scen]\n'
        'file = "room-32-32-4-random-1.scen"\ncount = 100\n'
        '[[moving_obstacles]]\nname = "M1"\ncenter = [30.0, 1.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n'
        '[sim]\nmethod = "paper"\nmax_steps = 3000\n',
        base=DATA)


def test_run_releases_the_gil_and_ctrl_c_stops_it_between_steps():
    sc = long_scenario()
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    timer = threading.Timer(0.4, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            catswarm.run(sc)
    finally:
        done.set()
        counter.join()
        timer.cancel()
    elapsed = time.perf_counter() - start
    assert elapsed < 0.4 + 0.5, f"Ctrl-C took {elapsed - 0.4:.2f} s to stop the run"
    assert len(ticks) > 50, "another Python thread ran while catswarm.run did"


def test_time_limit_stops_the_online_phase():
    run = catswarm.run(long_scenario(), time_limit=0.2)
    assert run.stopped and 0 < run.steps < 3000
    assert run.positions.shape[0] == run.steps + 1
    with pytest.raises(ValueError):
        catswarm.run(long_scenario(), time_limit=-1)


def test_bench_gives_one_row_per_instance(tmp_path):
    suite = tmp_path / "tiny.toml"
    suite.write_text('name = "tiny"\nmoves = [8, 4]\n[[maps]]\nname = "empty-8-8"\nrobots = [3]\n')
    rows = catswarm.bench(suite, data=DATA, jobs=1, out=tmp_path / "b")
    if not isinstance(rows, list):
        rows = rows.to_dict("records")
    assert [(r["map"], r["robots"], r["moves"]) for r in rows] == [("empty-8-8", 3, 8), ("empty-8-8", 3, 4)]
    assert all(r["status"] == "solved" and r["violations"] == 0 for r in rows)
    csv_lines = (tmp_path / "b" / "results.csv").read_text().splitlines()
    assert len(csv_lines) == 3
    # A row carries every column of results.csv, by the same name.
    missing = set(csv_lines[0].split(",")) - set(rows[0])
    assert not missing, missing
    assert all(r["impossible"] is False and r["unavoidable"] == 0 for r in rows)
    with pytest.raises(catswarm.ScenarioError, match="nowhere"):
        catswarm.bench(suite, data=tmp_path / "nowhere")
    with pytest.raises(TypeError):
        catswarm.bench(suite, colour=1)


def test_save_into_an_earlier_run_s_folder_leaves_only_this_run_s_files(cli, tmp_path):
    sc = catswarm.Scenario.from_file(PAPER)
    catswarm.run(sc).save(tmp_path / "py")
    (tmp_path / "py" / "solution.txt").write_text("0:(0,0),\n")
    catswarm.run(sc).save(tmp_path / "py", figures=False)
    assert sorted(files(tmp_path / "py")) == ["report.json", "trajectories.csv"]


def test_save_where_a_file_stands_raises_os_error(tmp_path):
    (tmp_path / "taken").write_text("")
    with pytest.raises(OSError, match="taken"):
        catswarm.run(catswarm.Scenario.from_file(PAPER)).save(tmp_path / "taken", figures=False)
