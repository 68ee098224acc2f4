"""Type stubs for catswarm (the Rust module catswarm._catswarm and the package around it)."""

from os import PathLike
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "PathLike[str]"]

class ScenarioError(ValueError):
    """The input cannot be used; the message is the CLI's (file, line, field or robot, fix)."""

class Scenario:
    """A validated scenario (the contract's fields)."""

    @staticmethod
    def from_file(path: _Path) -> Scenario:
        """Reads a scenario file (.toml, or .json with the same fields)."""
    @staticmethod
    def from_toml(text: str, base: Optional[_Path] = None) -> Scenario:
        """Validates TOML text; files it names are relative to ``base`` (default: cwd)."""
    @staticmethod
    def from_dict(d: dict[str, Any], base: Optional[_Path] = None) -> Scenario:
        """Validates a dict with the contract's fields."""
    @staticmethod
    def from_movingai(
        map_path: _Path,
        scen_path: _Path,
        count: int,
        moves: int = 8,
        separation: float = 1.0,
        blocks: int = 0,
        seed: int = 1,
    ) -> Scenario:
        """A MovingAI map with the first ``count`` agents of a .scen file."""
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def robots(self) -> list[str]:
        """Robot names in scenario order (the robot axis of every array)."""
    @property
    def blocks(self) -> list[str]:
        """Moving block names in scenario order."""
    @property
    def path(self) -> str: ...

class Run:
    """A finished run."""

    @property
    def summary(self) -> dict[str, Any]:
        """report.json's summary."""
    def report(self, reproducible: bool = False) -> dict[str, Any]:
        """report.json as a dict."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Shape (steps + 1, robots, 2), read-only."""
    @property
    def obstacles(self) -> npt.NDArray[np.float64]:
        """Moving blocks' centres, shape (steps + 1, blocks, 2), read-only."""
    @property
    def modes(self) -> npt.NDArray[np.str_]:
        """Shape (steps + 1, robots): start, path, seek, track, wait or arrived."""
    @property
    def steps(self) -> int: ...
    @property
    def stopped(self) -> bool:
        """The time limit stopped the online phase."""
    def verify(self) -> list[dict[str, Any]]:
        """The verifier's violations (kind, step, agents, distance); empty when none."""
    def save(
        self,
        dir: _Path,
        figures: bool = True,
        reproducible: bool = False,
        field_robot: Optional[str] = None,
    ) -> list[str]:
        """Writes the files `catswarm run --out DIR` writes; returns their paths."""
    def _repr_html_(self) -> str:
        """The replay page in a sandboxed iframe (Jupyter)."""

def run(scenario: Scenario, seed: Optional[int] = None, time_limit: Optional[float] = None) -> Run:
    """Runs the scenario without the GIL; Ctrl-C raises KeyboardInterrupt between steps."""

def plan(scenario: Scenario) -> list[npt.NDArray[np.float64]]:
    """The offline paths: one (points, 2) array per robot."""

def bench(suite_path: _Path, **options: Any) -> Any:
    """The suite's rows: a pandas DataFrame when pandas is importable, else a list of dicts."""
