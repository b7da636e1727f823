"""Scene fields given as Python data, turned into the JSON the Rust scene parser reads."""

import json
import math
from collections.abc import Mapping
from typing import Any, List, Tuple

from .errors import ConfigError


def _plain(value: Any, place: str, bad: List[Tuple[str, float]]) -> Any:
    """Mappings to dicts, sequences and arrays to lists, numpy scalars to Python numbers; notes
    every non-finite float by its place (`fluid.rest_density`, `gravity[1]`)."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()  # numpy arrays and scalars
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            bad.append((place, value))
        return value
    if isinstance(value, Mapping):
        return {
            str(k): _plain(v, f"{place}.{k}" if place else str(k), bad) for k, v in value.items()
        }
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{place}[{i}]", bad) for i, v in enumerate(value)]
    raise ConfigError(f"{place or 'scene'}: {type(value).__name__} is not scene data")


def scene_json(fields: Any) -> str:
    """JSON text of a scene's fields; raises ConfigError naming each non-finite number (JSON
    has none) and anything that is not plain data."""
    if not isinstance(fields, Mapping):
        raise ConfigError(f"scene fields must be a mapping, got {type(fields).__name__}")
    bad: List[Tuple[str, float]] = []
    try:
        plain = _plain(fields, "", bad)
    except RecursionError:
        raise ConfigError("scene fields are nested too deeply (or contain themselves)") from None
    if bad:
        lines = "\n".join(f"  - {place}: must be a finite number, got {v}" for place, v in bad)
        plural = "" if len(bad) == 1 else "s"
        raise ConfigError(f"invalid scene: {len(bad)} problem{plural}\n{lines}")
    return json.dumps(plain)
