"""sphfluid: particle-based fluid simulation for interactive applications, after Müller,
Charypar & Gross (SCA 2003), with headless rendering. All units are SI.

>>> import sphfluid
>>> sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=1000))
>>> sim.advance(0.1)
>>> sim.positions.shape
(1000, 3)
"""

from ._sphfluid import Renderer, Scene, Simulation, __version__, save_png, surface, view
from .study import run_case, study, study_cases
from .errors import (
    ArgumentError,
    ArrayTypeError,
    ConfigError,
    FileError,
    NoAdapterError,
    RenderError,
    SimulationError,
    SphError,
    TimeStepError,
)

__all__ = [
    "Scene",
    "Simulation",
    "Renderer",
    "surface",
    "save_png",
    "view",
    "study",
    "study_cases",
    "run_case",
    "__version__",
    "SphError",
    "ConfigError",
    "ArgumentError",
    "ArrayTypeError",
    "TimeStepError",
    "SimulationError",
    "NoAdapterError",
    "RenderError",
    "FileError",
]
