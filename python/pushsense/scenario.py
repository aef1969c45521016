"""Scenarios: the contract's input, from a dict, a JSON or TOML file, or a
`Scenario` object. Validation happens in the Rust core, which names the
offending field in every `ValueError`."""

from __future__ import annotations

import copy
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Union

from . import _core

try:  # Python 3.11+
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - 3.10
    import tomli as _toml  # type: ignore[no-redef]

ScenarioLike = Union["Scenario", Mapping[str, Any], str, os.PathLike]


class Scenario:
    """A validated push scenario.

    Plain data underneath (`to_dict()`), so it pickles and travels to worker
    processes; the validated core object is built once, on construction.
    """

    __slots__ = ("_data", "_core")

    def __init__(self, data: Mapping[str, Any]):
        if not isinstance(data, Mapping):
            raise ValueError(f"scenario: must be a mapping, got {type(data).__name__}")
        self._data = copy.deepcopy(dict(data))
        self._core = _core.parse_scenario(self._data)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        return cls(data)

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> Scenario:
        return cls(read_mapping(path))

    def to_dict(self) -> dict:
        return copy.deepcopy(self._data)

    def replace(self, **changes: Any) -> Scenario:
        """A copy with top-level keys replaced."""
        d = self.to_dict()
        d.update(changes)
        return Scenario(d)

    @property
    def duration(self) -> float:
        return self._core.duration

    def __getitem__(self, key: str) -> Any:
        return copy.deepcopy(self._data[key])

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and other._data == self._data

    def __repr__(self) -> str:
        f, o = self._data.get("finger", {}), self._data.get("object", {})
        return f"Scenario({f.get('type')} finger, {o.get('type')} object, {self.duration} s)"

    def __getstate__(self) -> dict:
        return self._data

    def __setstate__(self, state: dict) -> None:
        self._data = state
        self._core = _core.parse_scenario(state)


def read_mapping(path: str | os.PathLike, what: str = "scenario") -> dict:
    """A JSON (`.json`) or TOML (`.toml`) file as a dict; errors name `what`."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{what}: no such file: {p}")
    suffix = p.suffix.lower()
    try:
        if suffix == ".toml":
            with open(p, "rb") as fh:
                return _toml.load(fh)
        with open(p, encoding="utf-8") as fh:
            return json.load(fh)
    except (json.JSONDecodeError, _toml.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{what}: {p} is not valid {'TOML' if suffix == '.toml' else 'JSON'}: {e}") from None


def load_scenario(x: ScenarioLike) -> Scenario:
    """A `Scenario` from a `Scenario`, a dict, or a path to a JSON/TOML file."""
    if isinstance(x, Scenario):
        return x
    if isinstance(x, Mapping):
        return Scenario(x)
    if isinstance(x, (str, os.PathLike)):
        return Scenario.from_file(x)
    raise ValueError(f"scenario: expected a dict, a path or a Scenario, got {type(x).__name__}")
