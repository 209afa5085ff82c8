# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# Type stubs of the Python module limo_calib (python/src/module.cpp), installed next to the
# module so type checkers and IDEs read them. tests/python checks that every public name of the
# module appears here.
"""limo_calib: targetless calibration of a LiDAR on a spinning motor (LiMo-Calib)."""

import os
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, "os.PathLike[str]"]
#: A rig: a rig YAML path, a dict with the rig YAML's keys, or a Result (its calibrated rig).
RigLike = Union[PathLike, Dict[str, Any], "Result"]
#: A config: a config YAML path or a dict with its keys.
ConfigLike = Union[PathLike, Dict[str, Any]]

class Error(RuntimeError):
    """Base of every limo_calib error; str(e) is the CLI's message."""

    code: str

class ConfigError(Error):
    """A bad parameter, option or config/rig key (the CLI's exit code 3)."""

class IoError(Error):
    """A file that cannot be read or written (exit code 4)."""

class ParseError(Error):
    """A malformed file (exit code 5)."""

class InputError(Error):
    """Unusable data: wrong shapes, NaN, length mismatch, uncovered points (exit code 6)."""

class DegenerateError(Error):
    """Too few planes or normal directions to calibrate (exit code 7)."""

class NotConvergedError(Error):
    """The solver failed (exit code 8)."""

class Recording:
    """One recording: LiDAR points with times and the encoder samples recorded with them."""

    def __init__(
        self,
        points: npt.ArrayLike,
        times: npt.ArrayLike,
        encoder_times: npt.ArrayLike,
        encoder_angles: npt.ArrayLike,
        intensity: Optional[npt.ArrayLike] = None,
        name: str = "",
    ) -> None: ...
    @property
    def points(self) -> npt.NDArray[np.float64]:
        """N x 3 read-only view of the points [m], LiDAR frame."""
    @property
    def times(self) -> npt.NDArray[np.float64]:
        """N read-only point times [s]."""
    @property
    def intensity(self) -> Optional[npt.NDArray[np.float32]]:
        """N read-only intensities, or None."""
    @property
    def encoder_times(self) -> npt.NDArray[np.float64]:
        """M read-only encoder stamps [s]."""
    @property
    def encoder_angles(self) -> npt.NDArray[np.float64]:
        """M read-only raw encoder angles (the rig's motor.units)."""
    name: str
    @property
    def windowed(self) -> bool:
        """True when read_bag applied the input window already."""
    def __len__(self) -> int: ...

class Points:
    """What read_points read; unpacks as (points, times)."""

    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def times(self) -> npt.NDArray[np.float64]: ...
    @property
    def intensity(self) -> Optional[npt.NDArray[np.float32]]: ...
    @property
    def format(self) -> str: ...
    @property
    def time_field(self) -> str: ...
    @property
    def time_unit(self) -> str: ...
    @property
    def points_in_file(self) -> int: ...
    @property
    def dropped_zero(self) -> int: ...
    @property
    def dropped_nonfinite(self) -> int: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[npt.NDArray[np.float64]]: ...

class Result:
    """A calibration's outcome; dict keys are those of the result YAML."""

    @property
    def extrinsic(self) -> Dict[str, float]:
        """roll_deg, pitch_deg, yaw_deg, x_m, y_m, z_m of T_motor_lidar."""
    @property
    def time_offset_s(self) -> float: ...
    @property
    def verdict(self) -> str:
        """'ok', 'weak' or 'degenerate'."""
    @property
    def converged(self) -> bool: ...
    @property
    def stddev(self) -> Dict[str, float]:
        """1-sigma per estimated parameter (roll_deg, pitch_deg, x_m, y_m[, time_offset_s])."""
    @property
    def parameter_verdicts(self) -> Dict[str, str]: ...
    @property
    def hints(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def matrix(self) -> npt.NDArray[np.float64]:
        """4 x 4 T_motor_lidar."""
    @property
    def recordings(self) -> List[Dict[str, Any]]:
        """Per recording: counts and, per parameter, its information share, sensitivity, ..."""
    @property
    def rig(self) -> Dict[str, Any]:
        """The calibrated rig as a dict (extrinsic, motor, lidar)."""
    @property
    def initial(self) -> Dict[str, Any]: ...
    @property
    def runtime_s(self) -> float: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_yaml(self, path: Optional[PathLike] = None, reproducible: bool = False) -> Optional[str]:
        """Writes the result YAML to path (or returns its text when path is None)."""

class Simulation:
    """simulate()'s outcome; unpacks as (recording, truth)."""

    @property
    def recording(self) -> Recording: ...
    @property
    def truth(self) -> Dict[str, Any]: ...
    @property
    def initial(self) -> Dict[str, Any]: ...
    def __iter__(self) -> Iterator[Any]: ...

def read_points(
    path: PathLike, time_field: Optional[str] = None, time_unit: Optional[str] = None
) -> Points:
    """Reads a PCD or PLY scan (unpacks as (points, times))."""

def read_encoder(path: PathLike) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Reads an encoder CSV (time,angle) as (times, angles)."""

def read_files(
    points: PathLike,
    encoder: PathLike,
    rig: Optional[RigLike] = None,
    name: Optional[str] = None,
) -> Recording:
    """A scan file and its encoder CSV as one Recording."""

def read_bag(
    path: PathLike,
    lidar_topic: Optional[str] = None,
    motor_topic: Optional[str] = None,
    start: Optional[float] = None,
    duration: Optional[float] = None,
    rig: Optional[RigLike] = None,
    max_points: Optional[int] = None,
    name: Optional[str] = None,
) -> Recording:
    """Reads the input window of a ROS 1 / ROS 2 bag as a Recording."""

def calibrate(
    recordings: Union[Recording, Sequence[Recording]],
    rig: RigLike,
    config: Optional[ConfigLike] = None,
    method: str = "limo",
    threads: Optional[int] = None,
    seed: Optional[int] = None,
    time_offset: Optional[str] = None,
    progress: Optional[Callable[[str], Any]] = None,
) -> Result:
    """Calibrates T_motor_lidar from one recording or jointly from several."""

def assemble(
    recording: Recording, rig: RigLike, max_encoder_gap: Optional[float] = None
) -> npt.NDArray[np.float64]:
    """The motor-compensated N x 3 cloud in the base frame."""

def simulate(
    scene: str = "room",
    points: int = 500000,
    seed: int = 1,
    speed_rpm: Optional[float] = None,
    time_offset: float = 0.0,
    ripple: float = 0.0,
    range_noise: Optional[float] = None,
    angular_noise: Optional[float] = None,
    outliers: Optional[float] = None,
    dust: float = 0.0,
    multipath: float = 0.0,
    people: int = 0,
    robot_body: bool = False,
    encoder_rate: Optional[float] = None,
    units: str = "rad",
    max_angle_offset: Optional[float] = None,
    max_translation_offset: Optional[float] = None,
    real_scan: Optional[str] = None,
    name: str = "",
) -> Simulation:
    """A simulated recording with a known mount error (unpacks as (recording, truth))."""

def read_rig(rig: RigLike) -> Dict[str, Any]:
    """A rig read and checked by the library, as a dict with every key of the rig YAML."""

def default_config(method: str = "limo") -> Dict[str, Any]:
    """Every parameter with its default, as `limo config` prints it."""
