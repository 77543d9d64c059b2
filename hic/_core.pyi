"""Type stubs of hic._core, the compiled control step (cpp/module.cpp)."""

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

STATUS_BAD_SHAPE: int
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
