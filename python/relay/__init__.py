"""relay: design networks of orbital relay stations that pass payloads by momentum exchange.

Every function takes a script's text or the path of a ``.relay`` file, and keyword
overrides of its ``let`` constants (``spacing="0.6 km/s"``, ``mass=12``)::

    import relay
    r = relay.run("examples/base_case.relay")
    r.costs            # [{'energy_km2_s2': ..., 'eccentricity': ..., 'apsis_km': ...}]
    r.to_pandas("events")
    r.sample("S1", [0.0, 3600.0])   # numpy (2, 6): x, y, z [km], vx, vy, vz [km/s]

Errors in a script raise :class:`RelayError`, whose text is the rendered diagnostic and
whose ``diagnostics`` are :class:`Diagnostic` objects. Solves release the GIL.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Union

from . import _relay

__version__ = _relay.__version__

__all__ = [
    "Diagnostic",
    "RelayError",
    "Result",
    "check",
    "run",
    "sweep",
    "optimize",
    "test",
    "merge_monte_carlo",
    "__version__",
]


@dataclass(frozen=True)
class Diagnostic:
    """One problem in a script: an error, or a warning after ``simulate``."""

    code: str
    """The diagnostic's code, such as ``relay::unknown_name``."""
    severity: str
    """``error`` or ``warning``."""
    message: str
    """What is wrong."""
    help: Optional[str]
    """How to fix it."""
    file: Optional[str]
    """The file it is in."""
    span: Optional[tuple]
    """``(start, end)`` byte offsets into that file, if it points at text."""
    line: Optional[int]
    """First line, from 1."""
    column: Optional[int]
    """First column, from 1."""

    @staticmethod
    def _from_json(d: Dict[str, Any]) -> "Diagnostic":
        span = d.get("span")
        if isinstance(span, dict):
            span = (span.get("start"), span.get("end"))
        return Diagnostic(
            code=d.get("code", ""),
            severity=d.get("severity", "error"),
            message=d.get("message", ""),
            help=d.get("help"),
            file=d.get("file"),
            span=tuple(span) if span is not None else None,
            line=d.get("line"),
            column=d.get("column"),
        )


class RelayError(Exception):
    """A script that does not check, a mission that fails, or an output that cannot be
    written. ``str(err)`` is the rendered diagnostic; ``err.diagnostics`` the objects."""

    def __init__(self, rendered: str, diagnostics: Sequence[Diagnostic] = ()):
        super().__init__(rendered.rstrip("\n"))
        self.rendered = rendered
        self.diagnostics = list(diagnostics)


def _source(text_or_path: Union[str, "os.PathLike[str]"]) -> Dict[str, str]:
    """A script's text, or the path of a file (a path-like, or a string naming an existing
    file or ending in ``.relay``)."""
    if isinstance(text_or_path, os.PathLike):
        return {"path": os.fspath(text_or_path)}
    if not isinstance(text_or_path, str):
        raise TypeError("give a script's text or the path of a .relay file")
    looks_like_path = "\n" not in text_or_path and (
        text_or_path.endswith(".relay") or os.path.isfile(text_or_path)
    )
    return {"path": text_or_path} if looks_like_path else {"text": text_or_path}


def _overrides(overrides: Dict[str, Any]) -> List[tuple]:
    out = []
    for name, value in overrides.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise TypeError(
                f"override {name}: give a number or a quantity such as '0.6 km/s', not {value!r}"
            )
        out.append((name, repr(float(value)) if not isinstance(value, str) else value))
    return out


def check(text_or_path: Union[str, "os.PathLike[str]"], **overrides: Any) -> List[Diagnostic]:
    """Checks a script without running it; returns its warnings, raises on errors."""
    diags_json, rendered, ok = _relay.check(overrides=_overrides(overrides), **_source(text_or_path))
    diags = [Diagnostic._from_json(d) for d in json.loads(diags_json)]
    if not ok:
        raise RelayError(rendered, diags)
    return diags


class Result:
    """A solved mission: its tables as lists of dicts, and its trajectories."""

    def __init__(self, data: Dict[str, Any], mission: Any, warnings: List[Diagnostic]):
        self._data = data
        self._mission = mission
        self.warnings = warnings
        """Warnings of the run, as :class:`Diagnostic` objects."""

    @property
    def events(self) -> List[Dict[str, Any]]:
        """Every event in time order (ejections, attachments, restore burns)."""
        return self._data.get("events", [])

    @property
    def stations(self) -> List[Dict[str, Any]]:
        """Every station's initial and final orbit, flattened (``initial_a_km``, ...)."""
        rows = []
        for s in self._data.get("stations", []):
            row = {"name": s["name"]}
            for part in ("initial", "final"):
                for k, v in s.get(part, {}).items():
                    row[f"{part}_{k}"] = v
            for k, v in s.get("final_state", {}).items():
                row[f"final_{k}"] = v
            rows.append(row)
        return rows

    @property
    def payloads(self) -> List[Dict[str, Any]]:
        """Every payload's orbit and state at the mission's end, flattened (``final_a_km``,
        ...): free after a toss from a tether's tip, or its station's."""
        rows = []
        for p in self._data.get("payloads", []):
            row = {"name": p["name"]}
            for k, v in p.get("final", {}).items():
                row[f"final_{k}"] = v
            for k, v in p.get("final_state", {}).items():
                row[f"final_{k}"] = v
            rows.append(row)
        return rows

    @property
    def costs(self) -> List[Dict[str, Any]]:
        """The network's costs, one row."""
        c = self._data.get("costs")
        return [c] if c else []

    @property
    def convergence(self) -> List[Dict[str, Any]]:
        """The coupled solve's record, one row."""
        c = self._data.get("convergence")
        return [c] if c else []

    @property
    def drift(self) -> Optional[List[Dict[str, Any]]]:
        """Each throw's miss under J2 (when the script asks for it or flies J2)."""
        return self._data.get("drift")

    @property
    def optimization(self) -> Optional[Dict[str, Any]]:
        """What an ``optimize`` did (objective, method, seed, costs before and after)."""
        return self._data.get("optimization")

    @property
    def dispersion(self) -> Optional[Dict[str, Any]]:
        """The throws' misses, pickup probabilities and corrections (with ``dispersion`` in
        the script), and the Monte Carlo's under ``monte_carlo`` (with ``samples``)."""
        return self._data.get("dispersion")

    @property
    def mission_time_s(self) -> float:
        """Time of the last event, s."""
        return self._data.get("mission_time_s", 0.0)

    @property
    def data(self) -> Dict[str, Any]:
        """The whole object ``relay run --json`` prints."""
        return self._data

    @property
    def bodies(self) -> List[str]:
        """Stations and payloads, by name."""
        return self._mission.bodies()

    @property
    def script(self) -> str:
        """The solved (optimized) plan as a ``.relay`` script."""
        return self._mission.script()

    def sample(self, body: str, times_s: Sequence[float]):
        """The states of a station or payload at ``times_s`` (s from t = 0): a numpy array
        of shape (n, 6), x, y, z in km and vx, vy, vz in km/s."""
        import numpy as np

        times = [float(t) for t in np.atleast_1d(np.asarray(times_s, dtype=float))]
        flat = self._mission.sample(body, times)
        return np.asarray(flat, dtype=float).reshape(len(times), 6)

    def write_oem(self, folder: Union[str, "os.PathLike[str]"], step_s: float = 60.0) -> List[str]:
        """Writes CCSDS OEM files (one per station and payload) into ``folder``."""
        return self._mission.write_oem(os.fspath(folder), float(step_s))

    def write_czml(self, path: Union[str, "os.PathLike[str]"], step_s: Optional[float] = None) -> None:
        """Writes a CZML document for CesiumJS: sampled by each body's own orbit within the
        document's size budget, or every ``step_s`` seconds (or a little closer)."""
        self._mission.write_czml(os.fspath(path), None if step_s is None else float(step_s))

    def to_pandas(self, table: Optional[str] = None):
        """The tables as pandas DataFrames: one table by name (``events``, ``stations``,
        ``payloads``, ``costs``, ``convergence``, ``drift``), or a dict of them all."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas needs pandas: pip install pandas") from e
        names = ["events", "stations", "payloads", "costs", "convergence", "drift"]
        if table is not None and table not in names:
            raise ValueError(f"no table {table!r}; the tables are {', '.join(names)}")
        frames = {n: pd.DataFrame(getattr(self, n) or []) for n in names}
        return frames[table] if table else frames

    def __repr__(self) -> str:
        c = self.costs[0] if self.costs else {}
        return (
            f"<relay.Result: {len(self.events)} events, {len(self.stations)} stations, "
            f"energy {c.get('energy_km2_s2', float('nan')):.5e} km^2/s^2>"
        )


def run(
    text_or_path: Union[str, "os.PathLike[str]"],
    samples: Optional[int] = None,
    seed: int = 1,
    shard: Optional[Sequence[int]] = None,
    **overrides: Any,
) -> Result:
    """Checks, optimizes (if the script asks) and solves a script.

    ``samples`` flies a Monte Carlo of the script's ``dispersion`` as ``relay run FILE
    --samples N --seed S`` does (``shard=(k, n)``: only samples k, k+n, ...; join shards
    with :func:`merge_monte_carlo`). Other keywords give ``let`` constants other values.
    """
    mc = {"samples": samples, "seed": int(seed), "shard": tuple(shard) if shard else None}
    return _run(_source(text_or_path), overrides, mc)


def merge_monte_carlo(shards: Sequence["Result"]) -> Dict[str, Any]:
    """Joins the Monte Carlo shards of one script (each a :func:`run` with ``samples``,
    ``seed`` and ``shard``) as ``relay merge`` joins their JSON files."""
    try:
        return json.loads(_relay.merge_monte_carlo([json.dumps(r.data) for r in shards]))
    except ValueError as e:
        raise RelayError(str(e)) from None


def _run(src: Dict[str, str], overrides: Dict[str, Any], mc: Optional[Dict[str, Any]] = None) -> Result:
    try:
        out, rendered, code, mission = _relay.run(overrides=_overrides(overrides), **src, **(mc or {}))
    except ValueError as e:
        raise RelayError(str(e)) from None
    try:
        data = json.loads(out) if out else {}
    except ValueError:
        data = {}
    diags = [Diagnostic._from_json(d) for d in data.get("diagnostics", [])]
    if code != 0 or mission is None:
        raise RelayError(rendered or data.get("message") or "the run failed", diags)
    return Result(data, mission, [d for d in diags if d.severity == "warning"])


def sweep(
    text_or_path: Union[str, "os.PathLike[str]"],
    op: str,
    vary: str = "tof",
    start: float = 0.5,
    stop: float = 1.5,
    step: float = 0.05,
    **overrides: Any,
) -> List[Dict[str, Any]]:
    """Sweeps one operation as ``relay sweep FILE --op OP --vary VARY --from START --to STOP
    --step STEP`` does: one row per fraction of the planned arc angle or tof."""
    try:
        rows = _relay.sweep(op, vary, float(start), float(stop), float(step),
                            overrides=_overrides(overrides), **_source(text_or_path))
    except ValueError as e:
        raise RelayError(str(e)) from None
    return json.loads(rows)


def optimize(
    text_or_path: Union[str, "os.PathLike[str]"],
    objective: str = "energy",
    **settings: Any,
) -> Result:
    """Optimizes a script's free operations, as its own ``optimize`` statement would: the
    ``settings`` are the statement's fields (``method="cmaes"``, ``seed=1``,
    ``evaluations=3000``, ``margin="2 %"``); lists become relay lists. The script must
    not have an ``optimize`` of its own."""
    src = _source(text_or_path)
    if "path" in src:
        with open(src["path"], encoding="utf-8") as f:
            text = f.read()
    else:
        text = src["text"]

    def value(v: Any) -> str:
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, bool):
            raise TypeError("optimize settings are numbers, quantities or words")
        return repr(v) if isinstance(v, (int, float)) else str(v)

    fields = ", ".join(f"{k}: {value(v)}" for k, v in settings.items())
    stmt = f"\noptimize {objective}" + (f" {{ {fields} }}" if fields else "") + "\n"
    # The text with its statement, standing where the file stands (for its `use` paths).
    return _run(dict(src, text=text + stmt), {})


def test(
    *paths: Union[str, "os.PathLike[str]"],
    bless: bool = False,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    filter: Optional[str] = None,
    jobs: int = 0,
) -> List[Dict[str, Any]]:
    """Runs the mission tests under ``paths`` (default: the current folder) as ``relay
    test`` does: every ``expect``, and each script against its snapshot. One dict per
    script: ``path``, ``verdict`` (``passed``, ``failed``, ``skipped``), ``reasons``,
    ``expectations`` (each with ``quantity``, ``compare``, ``expected``, ``got``, ``unit``,
    ``passed``, ``line``) and ``blessed``."""
    names = [os.fspath(p) for p in paths] or ["."]
    try:
        return json.loads(_relay.test(names, bless, rtol, atol, filter, int(jobs)))
    except OSError as e:
        raise RelayError(str(e)) from None
