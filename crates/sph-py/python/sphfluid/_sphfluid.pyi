"""Type stubs for the compiled part of sphfluid (hand-written; checked by mypy.stubtest)."""

import os
from typing import Any, ClassVar, Literal, Mapping, Optional, Sequence, Tuple, Union, final, overload

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "Renderer",
    "Scene",
    "Simulation",
    "__version__",
    "run_study_case",
    "save_png",
    "study_cases",
    "surface",
    "view",
]

_ArrayLike = npt.ArrayLike
_Vec3 = Union[Sequence[float], npt.NDArray[np.floating[Any]]]

@final
class Scene:
    """A complete scene description; field names and units (SI) as in the Rust `Scene`."""

    def __new__(cls, **fields: Any) -> "Scene": ...
    @classmethod
    def from_dict(cls, fields: Mapping[str, Any]) -> "Scene": ...
    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"]) -> "Scene": ...
    @classmethod
    def from_toml(cls, text: str) -> "Scene": ...
    @classmethod
    def from_json(cls, text: str) -> "Scene": ...
    @classmethod
    def dam_break(cls, particles: int = 10000) -> "Scene": ...
    @classmethod
    def martin_moyce(cls, spacing: float = 0.004, depth: float = 0.04) -> "Scene": ...
    @classmethod
    def muller2003_water(cls) -> "Scene": ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    def __eq__(self, value: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...

@final
class Simulation:
    """A running simulation; array properties return new arrays (one copy per access)."""

    def __new__(
        cls, scene: Union[Scene, Mapping[str, Any], str, "os.PathLike[str]"]
    ) -> "Simulation": ...
    def step(self, dt: float) -> None: ...
    def advance(self, duration: float) -> None: ...
    def advance_to(self, time: float) -> None: ...
    @property
    def time(self) -> float: ...
    def __len__(self) -> int: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def spacing(self) -> float: ...
    @property
    def positions(self) -> npt.NDArray[np.float32]: ...
    @property
    def velocities(self) -> npt.NDArray[np.float32]: ...
    @property
    def densities(self) -> npt.NDArray[np.float32]: ...
    @property
    def pressures(self) -> npt.NDArray[np.float32]: ...
    @property
    def ids(self) -> npt.NDArray[np.uint32]: ...
    def set_positions(self, positions: _ArrayLike) -> None: ...
    def set_velocities(self, velocities: _ArrayLike) -> None: ...
    def add_particles(
        self, positions: _ArrayLike, velocities: Optional[_ArrayLike] = None
    ) -> Tuple[int, int]: ...
    @property
    def diagnostics(self) -> dict[str, Any]: ...
    def time_step_limits(self) -> dict[str, float]: ...
    @property
    def interaction(self) -> Optional[dict[str, Any]]: ...
    def set_interaction(self, position: _Vec3, radius: float, strength: float) -> None: ...
    def clear_interaction(self) -> None: ...
    def move_interaction(self, position: _Vec3) -> None: ...
    @property
    def collider_count(self) -> int: ...
    @property
    def collider_forces(self) -> npt.NDArray[np.float32]: ...
    @property
    def boundary_particle_count(self) -> int: ...
    def collider_pose(
        self, index: int
    ) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]: ...
    def set_collider_pose(
        self, index: int, translation: _Vec3, rotation: Optional[_Vec3] = None
    ) -> None: ...
    def collider_velocity(
        self, index: int
    ) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]: ...
    def set_collider_velocity(
        self, index: int, linear: _Vec3, angular: Optional[_Vec3] = None
    ) -> None: ...

@final
class Renderer:
    """A headless renderer of fixed image size on the best adapter there is."""

    def __new__(cls, width: int = 640, height: int = 360) -> "Renderer": ...
    @property
    def adapter(self) -> str: ...
    @property
    def size(self) -> Tuple[int, int]: ...
    def render(
        self,
        simulation: Simulation,
        mode: Literal["splats", "surface", "fluid"] = "splats",
        colour_by: Optional[Literal["speed", "density", "pressure"]] = None,
        value_range: Optional[Sequence[float]] = None,
        colour_map: Optional[Literal["viridis", "inferno", "cividis", "turbo"]] = None,
        camera: Optional[Mapping[str, Any]] = None,
        radius: Optional[float] = None,
        cell_size: Optional[float] = None,
        iso_level: Optional[float] = None,
        fluid: Optional[Mapping[str, Any]] = None,
    ) -> npt.NDArray[np.uint8]: ...

@overload
def surface(
    particles: Union[Simulation, _ArrayLike],
    spacing: Optional[float] = None,
    cell_size: Optional[float] = None,
    kernel_radius: Optional[float] = None,
    iso_level: float = 0.5,
    normals: Literal[False] = False,
) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32]]: ...
@overload
def surface(
    particles: Union[Simulation, _ArrayLike],
    spacing: Optional[float] = None,
    cell_size: Optional[float] = None,
    kernel_radius: Optional[float] = None,
    iso_level: float = 0.5,
    *,
    normals: Literal[True],
) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.float32]]: ...
@overload
def surface(
    particles: Union[Simulation, _ArrayLike],
    spacing: Optional[float] = None,
    cell_size: Optional[float] = None,
    kernel_radius: Optional[float] = None,
    iso_level: float = 0.5,
    normals: bool = False,
) -> Union[
    Tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32]],
    Tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.float32]],
]: ...
def save_png(image: npt.NDArray[np.uint8], path: Union[str, "os.PathLike[str]"]) -> None: ...
def view(
    sim_or_scene: Union[Simulation, Scene, Mapping[str, Any], str, "os.PathLike[str]"],
    *,
    width: int = 1280,
    height: int = 720,
    frames: Optional[int] = None,
    record: Optional[Union[str, "os.PathLike[str]"]] = None,
    script: Optional[Union[str, "os.PathLike[str]"]] = None,
    stats: Optional[Union[str, "os.PathLike[str]"]] = None,
    save_on_exit: Optional[Union[str, "os.PathLike[str]"]] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    vsync: bool = True,
) -> Simulation: ...
def study_cases(quick: bool = True) -> str: ...
def run_study_case(case: str) -> str: ...
