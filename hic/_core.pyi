"""Type stubs of hic._core: the compiled control step and the plant's RK4 (cpp/)."""

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

STATUS_BAD_SHAPE: int
COMPILER: str
CONSTANTS: dict[str, float]

def log3(rotation: npt.NDArray[np.float64]) -> tuple[float, float, float]: ...
def is_rotation(matrix: npt.NDArray[np.float64]) -> bool: ...

class Step:
    def __init__(
        self,
        mem: npt.NDArray[np.float64],
        kinds: Sequence[str],
        parents: Sequence[int],
        axes: Sequence[float],
        placements: Sequence[float],
        masses: Sequence[float],
        levers: Sequence[float],
        rotational_inertias: Sequence[float],
        armature: Sequence[float],
        gravity: Sequence[float],
        frame_joint: int,
        frame_placement: Sequence[float],
        posture: bool,
    ) -> None: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    def call(
        self,
        q: npt.NDArray[np.float64],
        v: npt.NDArray[np.float64],
        force: npt.NDArray[np.float64],
        position_desired: npt.NDArray[np.float64],
        velocity_desired: npt.NDArray[np.float64],
        acceleration_desired: npt.NDArray[np.float64],
        force_desired: float,
        rotation_desired: npt.NDArray[np.float64],
    ) -> tuple[int, bool, bool, float, bool, bool, float, bool]: ...
    def terms(
        self, q: npt.NDArray[np.float64], v: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], ...]: ...

PLANT_NO_SURFACE: int
PLANT_PLANE: int
PLANT_SPHERE: int
PLANT_CYLINDER: int
PLANT_STATUS_OK: int
PLANT_STATUS_DEGENERATE: int

class PlantRk4:
    """The plant's RK4 steps in C++ (cpp/plant.hpp); hic._compiled_rk4 drives it."""

    def __init__(
        self,
        kinds: Sequence[str],
        parents: Sequence[int],
        axes: Sequence[float],
        placements: Sequence[float],
        masses: Sequence[float],
        levers: Sequence[float],
        rotational_inertias: Sequence[float],
        armature: Sequence[float],
        gravity: Sequence[float],
        frame_joint: int,
        frame_placement: Sequence[float],
        surface: int,
        stiffness: float,
        friction: float,
        slope: float,
        vector: Sequence[float],
        scalar: float,
        axis: Sequence[float],
        damping: Sequence[float],
    ) -> None: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    def load(self, q: npt.NDArray[np.float64], v: npt.NDArray[np.float64]) -> int: ...
    def steps(self, tau: npt.NDArray[np.float64], dt: float, steps: int) -> int: ...
    @property
    def q(self) -> npt.NDArray[np.float64]: ...
    @property
    def v(self) -> npt.NDArray[np.float64]: ...
    @property
    def force_normal(self) -> float: ...
    @property
    def depth(self) -> float: ...
    @property
    def force(self) -> npt.NDArray[np.float64]: ...
    @property
    def position(self) -> npt.NDArray[np.float64]: ...
    @property
    def in_contact(self) -> bool: ...
    @property
    def jacobian(self) -> npt.NDArray[np.float64]: ...
    @property
    def degenerate_position(self) -> npt.NDArray[np.float64]: ...
