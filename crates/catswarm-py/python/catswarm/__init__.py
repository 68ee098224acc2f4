"""catswarm from Python: plan and simulate many robots among static and moving obstacles.

The same planner, the same run and the same files as the ``catswarm`` command line::

    import catswarm
    sc = catswarm.Scenario.from_file("scenarios/paper.toml")
    run = catswarm.run(sc, seed=1)
    run.summary["reached"], run.positions.shape   # (12, (steps + 1, 12, 2))
    run.save("out")                               # what `catswarm run --out out` writes
"""

from ._catswarm import Run, Scenario, ScenarioError, plan, run
from ._catswarm import _bench

__all__ = ["Run", "Scenario", "ScenarioError", "bench", "plan", "run"]


def bench(suite_path, **options):
    """Runs a benchmark suite as ``catswarm bench SUITE`` does.

    Options: ``data`` (the MovingAI folder; default ``../shared/data/mapf``), ``out`` (also
    write results.csv, summary.md and scaling.svg there), ``time_limit`` (seconds per instance),
    ``jobs`` (instances at a time). Returns one row per instance with results.csv's columns:
    a pandas DataFrame when pandas is importable, else a list of dicts.
    """
    unknown = set(options) - {"data", "out", "time_limit", "jobs"}
    if unknown:
        raise TypeError(f"bench() got unexpected options: {', '.join(sorted(unknown))}")
    rows = _bench(str(suite_path), **{k: (str(v) if k in ("data", "out") and v is not None else v)
                                      for k, v in options.items()})
    try:
        import pandas
    except ImportError:
        return rows
    return pandas.DataFrame(rows)
