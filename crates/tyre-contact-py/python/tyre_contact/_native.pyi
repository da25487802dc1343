"""Type stubs of the extension module (the Rust side of :mod:`tyre_contact`)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class InputError(ValueError):
    """Bad input data or parameter; the message is the command's one-line error."""

class ReadError(OSError):
    """A file that cannot be read; the message is the command's one-line error."""

class Profile:
    """A road profile: heights ``z`` (m) at spacing ``dx`` (m) along travel."""

    def __init__(self, z: npt.ArrayLike, dx: float, name: Optional[str] = None) -> None: ...
    @property
    def z(self) -> npt.NDArray[np.float64]: ...
    @property
    def dx(self) -> float: ...
    @property
    def x(self) -> npt.NDArray[np.float64]: ...
    @property
    def x0(self) -> float: ...
    @property
    def dropout_fraction(self) -> float: ...
    @property
    def longest_gap(self) -> float: ...
    @property
    def trimmed(self) -> Optional[Tuple[float, float]]: ...
    @property
    def name(self) -> str: ...
    @property
    def length(self) -> float: ...
    def describe(self) -> str: ...
    def __len__(self) -> int: ...

class Surface:
    """An areal surface: ``z[j, i]`` (m), rows across travel (``dy``), columns along (``dx``)."""

    def __init__(
        self, z: npt.ArrayLike, dx: float, dy: float, name: Optional[str] = None
    ) -> None: ...
    @property
    def z(self) -> npt.NDArray[np.float64]: ...
    @property
    def dx(self) -> float: ...
    @property
    def dy(self) -> float: ...
    @property
    def nx(self) -> int: ...
    @property
    def ny(self) -> int: ...
    @property
    def dropout_fraction(self) -> float: ...
    @property
    def name(self) -> str: ...
    def describe(self) -> str: ...

def read(
    path: Union[str, os.PathLike[str]],
    format: str = "auto",
    units: str = "m",
    dx: Optional[float] = None,
    dy: Optional[float] = None,
    max_gap: float = 0.01,
    max_dropouts: float = 0.2,
) -> Union[Profile, Surface]:
    """Reads a profile or surface file (csv, captif, grid, x3p, sdf, gwyddion, sur, crg)."""

def default_surface(seed: int = 1) -> Surface:
    """The embedded default particulate surface (the command's input without ``--input``)."""

def strip(surface: Surface, variant: str = "triple", width: float = 0.01) -> Profile:
    """The strip profile (single, triple or full) of the centre strip of a surface."""

class EnvelopeRun:
    """The result of ``envelope``: the levels, and the command's JSON object on request."""

    def level(self, key: str) -> npt.NDArray[Any]: ...
    def json_text(self) -> str: ...
    @property
    def dx(self) -> float: ...
    @property
    def samples(self) -> int: ...
    @property
    def segment_length(self) -> float: ...
    @property
    def segments(self) -> int: ...
    @property
    def input(self) -> str: ...

def envelope(
    data: Union[Profile, Surface, npt.ArrayLike],
    coarsest: float = 0.2,
    levels: Optional[int] = None,
    segment: Optional[float] = None,
    strip: str = "triple",
    strip_width: float = 0.01,
    keep_envelopes: bool = False,
    dx: Optional[float] = None,
) -> Tuple[EnvelopeRun, List[Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]]: ...
def pressure(
    data: Union[Profile, Surface],
    tyre: Optional[str] = None,
    operating_pressure: float = 2e5,
    model: str = "bearing",
    coarsest: float = 0.2,
    levels: Optional[int] = None,
    strip: str = "triple",
    strip_width: float = 0.01,
    compare_exact: bool = False,
    pressures: Optional[Sequence[float]] = None,
    window: Optional[Tuple[float, float]] = None,
) -> Dict[str, Any]: ...
def exact(
    surface: Surface,
    pressures: Optional[Sequence[float]] = None,
    tyre: Optional[str] = None,
    window: Optional[Tuple[float, float]] = None,
) -> Dict[str, Any]: ...
def rolling(
    data: Union[Profile, Surface],
    load: Optional[float] = None,
    speed_kmh: float = 50.0,
    tracks: Optional[int] = None,
    dynamics: Optional[str] = None,
    tyre: Optional[str] = None,
    approach: Optional[float] = None,
    track_seed: int = 1,
    duration: Optional[float] = None,
    fixed_patch: bool = False,
    static_contact_stiffness: Optional[float] = None,
    grid_spacing: float = 2.5e-4,
    road_law: str = "consistent",
    max_steps: Optional[int] = None,
    strip: str = "triple",
    strip_width: float = 0.01,
    probes: Sequence[float] = ...,
    snapshots: Sequence[float] = ...,
    dynamics_dx: float = 1e-3,
    dynamics_dt: Optional[float] = None,
    dynamics_solver: str = "auto",
    dynamics_axle: str = "settled",
) -> Dict[str, Any]: ...
def texture(
    data: Union[Profile, Surface],
    preset: str = "iso",
    spike_alpha: Optional[float] = None,
    slope: Optional[str] = None,
    segment_length: Optional[float] = None,
) -> Dict[str, Any]: ...
def tyre_json(json: Optional[str] = None) -> str: ...
def rust_envelope_seconds(
    data: Union[Profile, Surface, npt.ArrayLike],
    repeats: int = 5,
    coarsest: float = 0.2,
    dx: Optional[float] = None,
) -> float:
    """Seconds per call of the Rust program that ``envelope`` is measured against: on an
    array with ``dx``, building the profile from a slice (copy and checks) and
    ``cli::envelope::in_memory``; on a Profile or Surface, ``in_memory`` alone."""
