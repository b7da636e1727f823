"""The speed-accuracy study from Python: the same cases and measurements as `sphfluid study`,
spread over any `concurrent.futures.Executor` (a process pool, or a dask.distributed or Ray
executor for a cluster).

>>> import sphfluid
>>> from concurrent.futures import ProcessPoolExecutor
>>> cases = [c for c in sphfluid.study_cases(quick=True) if c["benchmark"] == "dam_break"][:2]
>>> with ProcessPoolExecutor(2) as pool:
...     results = sphfluid.study(cases, executor=pool)
>>> sorted(results[0]["metrics"])
['front_bias', 'front_past_ritter', 'front_rms', 'height_rms']

Each case is a dict with ``benchmark``, ``resolution``, ``solver``, ``cfl``, ``support_ratio``,
``boundary``, ``surface_tension``, ``kernel`` (``None`` for the default), ``viscosity`` (Pa·s, ``None`` for the
benchmark's), ``no_slip`` and ``depth`` (the dam break's tank depth over its column width, ``None`` for a slab); each result a dict with the case, ``particles``,
``spacing``, ``simulated`` (s), ``steps``, ``wall_seconds``, ``peak_memory_bytes``,
``metrics`` (name to error; ``front_bias`` is signed) and ``failure``, plus ``wall_per_simulated`` and
``particle_steps_per_second``. Runs are deterministic: everything but the three costs is the
same however and wherever a case runs.
"""

from __future__ import annotations

import csv
import json
import os
from concurrent.futures import Executor
from typing import Any, Dict, Iterable, List, Mapping, Optional, Union

from . import _sphfluid
from ._fields import scene_json

#: The result keys that measure cost, not the physics: they vary from run to run.
COST_KEYS = (
    "wall_seconds",
    "peak_memory_bytes",
    "wall_per_simulated",
    "particle_steps_per_second",
)


def study_cases(quick: bool = True) -> List[Dict[str, Any]]:
    """The study grid's cases: the coarse grid with ``quick``, else the full one."""
    cases: List[Dict[str, Any]] = json.loads(_sphfluid.study_cases(bool(quick)))
    return cases


def run_case(case: Mapping[str, Any]) -> Dict[str, Any]:
    """Runs one case and returns its result (raises `ConfigError` for an invalid case)."""
    if not isinstance(case, Mapping):
        raise TypeError(f"a study case must be a mapping, got {type(case).__name__}")
    result: Dict[str, Any] = json.loads(_sphfluid.run_study_case(scene_json(case)))
    simulated = max(result["simulated"], 1e-300)
    wall = max(result["wall_seconds"], 1e-300)
    result["wall_per_simulated"] = result["wall_seconds"] / simulated
    result["particle_steps_per_second"] = result["particles"] * result["steps"] / wall
    return result


def study(
    cases: Optional[Iterable[Mapping[str, Any]]] = None,
    *,
    quick: bool = True,
    executor: Optional[Executor] = None,
    out: Union[None, str, "os.PathLike[str]"] = None,
) -> List[Dict[str, Any]]:
    """Runs `cases` (by default the ``quick`` or full grid) and returns their results in the
    same order. With `executor`, each case is submitted to it (`Executor.submit`), so the runs
    spread over its workers; without, they run here one after another. With `out`, the results
    are also written to ``out/study.csv`` (one row per run, one column per metric)."""
    todo = list(study_cases(quick) if cases is None else cases)
    for i, case in enumerate(todo):
        if not isinstance(case, Mapping):
            raise TypeError(f"cases[{i}] must be a mapping, got {type(case).__name__}")
    if executor is None:
        results = [run_case(c) for c in todo]
    else:
        if not hasattr(executor, "submit"):
            raise TypeError(
                f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}"
            )
        futures = [executor.submit(run_case, dict(c)) for c in todo]
        results = [f.result() for f in futures]
    if out is not None:
        write_csv(results, os.path.join(os.fspath(out), "study.csv"))
    return results


def same_result(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    """Whether two results agree in everything but their costs."""
    return {k: v for k, v in a.items() if k not in COST_KEYS} == {
        k: v for k, v in b.items() if k not in COST_KEYS
    }


def write_csv(results: List[Dict[str, Any]], path: Union[str, "os.PathLike[str]"]) -> None:
    """Writes one row per result: the case's knobs, the costs, then every metric."""
    metrics = sorted({m for r in results for m in r["metrics"]})
    knobs = ["benchmark", "resolution", "solver", "cfl", "support_ratio", "boundary"]
    knobs += ["surface_tension", "kernel", "viscosity", "no_slip", "depth"]
    columns = knobs + ["particles", "steps", "simulated"] + list(COST_KEYS) + metrics
    folder = os.path.dirname(os.fspath(path))
    if folder:
        os.makedirs(folder, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns + ["failure"])
        for r in results:
            row = [r["case"].get(k) for k in knobs]
            row += [r[k] for k in ["particles", "steps", "simulated", *COST_KEYS]]
            row += [r["metrics"].get(m, "") for m in metrics]
            writer.writerow(row + [r["failure"] or ""])
