"""Tyre-road contact forces from measured road texture, on numpy arrays.

The chain of the ``tyre-contact`` command (R. J. Pinnington's particle-envelope method) from
Python: read or build a road profile or surface, decompose it into peak envelopes, derive
the pressure-displacement law of the tread, solve the exact elastic contact, roll a tyre
over it, and compute the ISO 13473-1 texture depth.

Every result has ``to_dict()``, equal to the command's ``--json`` object on the same input
(the same Rust function builds both), and attributes that read it as numpy arrays. SI units
throughout. Errors raise :class:`InputError` (a ``ValueError``) or :class:`ReadError` (an
``OSError``) with the command's one-line message. The computations release the GIL.

Example::

    import tyre_contact as tc
    road = tc.read("captif.dat")
    curve = tc.pressure(road)
    print(curve.operating_point["displacement"], curve.secant_stiffness)
"""

from __future__ import annotations

import json as _json
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _native
from ._native import (
    InputError,
    ReadError,
    Profile,
    Surface,
    default_surface,
    read,
    strip,
)

__version__ = _native.__version__

__all__ = [
    "InputError",
    "ReadError",
    "Profile",
    "Surface",
    "Tyre",
    "read",
    "default_surface",
    "strip",
    "envelope",
    "pressure",
    "exact",
    "rolling",
    "texture",
    "EnvelopeResult",
    "PressureResult",
    "ExactResult",
    "RollingResult",
    "TextureResult",
]

Data = Union[Profile, Surface]

#: The mean pressures of ``tyre-contact exact`` without ``--pressures`` (Pa).
DEFAULT_PRESSURES = (1e4, 3e4, 1e5, 2e5, 5e5, 1e6, 2e6)


class Tyre:
    """Tyre parameters: the paper's car tyre, with the fields given replaced.

    ``Tyre(youngs_modulus=5e6, width=0.16)``; the field names are those of the command's
    tyre files (``Tyre().to_dict()`` lists them). Unknown fields and invalid values raise
    :class:`InputError`.
    """

    def __init__(self, **fields: Any) -> None:
        self._fields: Dict[str, Any] = _json.loads(_native.tyre_json(_json.dumps(fields)))

    def to_dict(self) -> Dict[str, Any]:
        """All the fields, as the command's JSON ``tyre`` object."""
        return dict(self._fields)

    def __getattr__(self, name: str) -> Any:
        try:
            return self.__dict__["_fields"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __repr__(self) -> str:
        return "Tyre(" + ", ".join(f"{k}={v!r}" for k, v in self._fields.items()) + ")"

    def _json(self) -> str:
        return _json.dumps(self._fields)


def _tyre_json(tyre: Optional[Tyre]) -> Optional[str]:
    if tyre is None:
        return None
    if not isinstance(tyre, Tyre):
        raise TypeError(f"tyre must be a tyre_contact.Tyre, got {type(tyre).__name__}")
    return tyre._json()


def _column(rows: Sequence[Dict[str, Any]], key: str, dtype: Any = float) -> np.ndarray:
    return np.array([r[key] for r in rows], dtype=dtype)


class _Result:
    """A result: the command's JSON object, read through attributes."""

    def __init__(self, d: Dict[str, Any]) -> None:
        self._d = d

    def to_dict(self) -> Dict[str, Any]:
        """The command's ``--json`` object on the same input (a deep copy)."""
        return _json.loads(_json.dumps(self._d))

    def __getitem__(self, key: str) -> Any:
        return self._d[key]

    def __repr__(self) -> str:
        return f"{type(self).__name__}(input={self._d.get('input', '?')!r})"


class EnvelopeResult(_Result):
    """Peak-envelope decomposition (``tyre-contact envelope``): one entry a level.

    Level arrays (SI units): ``n``, ``q`` (samples), ``search_length``, ``peaks``,
    ``mean_envelope``, ``step``, ``displacement``, ``contacts``, ``contact_diameter``,
    ``mean_interval`` (the mean across segments when there are several), read from the Rust
    result (new arrays on each access, equal to the JSON's numbers). ``to_dict()`` builds the
    command's JSON object when called. With ``envelope(..., envelopes=True)``,
    ``envelopes`` holds per segment ``(z, w)``: the analysed heights and the envelopes, one
    row a level.
    """

    def __init__(self, run: "_native.EnvelopeRun", envelopes: List[Tuple[np.ndarray, np.ndarray]]):
        self._run = run
        self._cached: Optional[Dict[str, Any]] = None
        self.envelopes = envelopes

    @property
    def _d(self) -> Dict[str, Any]:  # type: ignore[override]
        if self._cached is None:
            self._cached = _json.loads(self._run.json_text())
        return self._cached

    def to_dict(self) -> Dict[str, Any]:
        """The command's ``--json`` object on the same input (a new object on each call)."""
        return _json.loads(self._run.json_text())

    def __repr__(self) -> str:
        return f"EnvelopeResult(input={self._run.input!r})"

    def _levels(self, key: str) -> np.ndarray:
        return self._run.level(key)

    n = property(lambda self: self._levels("n"), doc="Level index.")
    q = property(lambda self: self._levels("q"), doc="Search interval (samples).")
    search_length = property(lambda self: self._levels("search_length"), doc="q dx (m).")
    peaks = property(lambda self: self._levels("peaks"), doc="Registered peaks.")
    mean_envelope = property(lambda self: self._levels("mean_envelope"), doc="wbar_n (m).")
    step = property(lambda self: self._levels("step"), doc="W_n (m).")
    displacement = property(lambda self: self._levels("displacement"), doc="eq. 11 (m).")
    contacts = property(lambda self: self._levels("contacts"), doc="Contacts.")
    contact_diameter = property(lambda self: self._levels("contact_diameter"), doc="d_n (m).")
    mean_interval = property(lambda self: self._levels("mean_interval"), doc="L_n (m).")
    dx = property(lambda self: self._run.dx, doc="Sample spacing (m).")
    samples = property(lambda self: self._run.samples, doc="Samples analysed.")
    segment_length = property(lambda self: self._run.segment_length, doc="Segment length (m).")
    segments = property(lambda self: self._run.segments, doc="Number of segments.")


class PressureResult(_Result):
    """Pressure against displacement (``tyre-contact pressure``).

    ``curve_pressure`` / ``curve_displacement``: the law of ``model`` (Pa, m);
    ``levels`` arrays via ``level(key)`` (``displacement``, ``pressure``, ``k_total``, ...);
    ``operating_point``, ``secant_stiffness``, ``k_tread``, ``fit_eq13``, ``fit_eq15``,
    ``law`` as in the JSON.
    """

    def level(self, key: str) -> np.ndarray:
        """A column of the level table (e.g. ``"pressure"``, ``"k_bending"``)."""
        return _column(self._d["levels"], key)

    curve_pressure = property(lambda self: _column(self._d["curve"], "pressure"))
    curve_displacement = property(lambda self: _column(self._d["curve"], "displacement"))
    operating_point = property(lambda self: dict(self._d["operating_point"]))
    secant_stiffness = property(lambda self: self._d["secant_stiffness"])
    k_tread = property(lambda self: self._d["k_tread"])
    fit_eq13 = property(lambda self: dict(self._d["fit_eq13"]))
    fit_eq15 = property(lambda self: dict(self._d["fit_eq15"]))
    law = property(lambda self: dict(self._d["law"]))
    model = property(lambda self: self._d["model"])


class ExactResult(_Result):
    """Exact elastic contact (``tyre-contact exact``): one entry a mean pressure."""

    def _points(self, key: str, dtype: Any = float) -> np.ndarray:
        return _column(self._d["pressures"], key, dtype)

    pressure = property(lambda self: self._points("pressure"), doc="Mean pressure (Pa).")
    approach = property(lambda self: self._points("approach"), doc="Approach (m).")
    mean_gap = property(lambda self: self._points("mean_gap"), doc="Mean gap (m).")
    contact_fraction = property(lambda self: self._points("contact_fraction"))
    islands = property(lambda self: self._points("islands", np.int64))
    max_pressure = property(lambda self: self._points("max_pressure"))
    e_star = property(lambda self: self._d["e_star"])


class RollingResult(_Result):
    """Static patch and rolling forces (``tyre-contact rolling``).

    Static patch arrays: ``x``, ``w``, ``static_pressure``, ``static_envelope``,
    ``k_static``, ``k_dynamic``; forces: ``time``, ``total``, ``long_wave``, ``contacts``,
    ``stiffness``, ``per_track`` (tracks by steps); spectrum: ``third_octave_hz``,
    ``third_octave_db`` (re 1 N); ``static`` / ``forces`` / ``dynamics`` dicts as in the JSON.
    """

    static = property(lambda self: self._d["static"])
    forces = property(lambda self: self._d["forces"])
    dynamics = property(lambda self: self._d.get("dynamics"))
    x = property(lambda self: np.array(self._d["static"]["x"], dtype=float))
    w = property(lambda self: np.array(self._d["static"]["w"], dtype=float))
    static_pressure = property(lambda self: np.array(self._d["static"]["pressure"], dtype=float))
    static_envelope = property(
        lambda self: np.array(self._d["static"]["static_envelope"], dtype=float)
    )
    k_static = property(lambda self: np.array(self._d["static"]["k_static"], dtype=float))
    k_dynamic = property(lambda self: np.array(self._d["static"]["k_dynamic"], dtype=float))
    total = property(lambda self: np.array(self._d["forces"]["total"], dtype=float))
    long_wave = property(lambda self: np.array(self._d["forces"]["long_wave"], dtype=float))
    contacts = property(lambda self: np.array(self._d["forces"]["contacts"], dtype=np.int64))
    stiffness = property(lambda self: np.array(self._d["forces"]["stiffness"], dtype=float))
    per_track = property(lambda self: np.array(self._d["forces"]["per_track"], dtype=float))

    @property
    def time(self) -> np.ndarray:
        """Time of each step (s): ``k dt``."""
        f = self._d["forces"]
        return np.arange(len(f["total"])) * f["dt"]

    third_octave_hz = property(
        lambda self: _column(self._d["forces"]["third_octave"], "centre_hz")
    )
    third_octave_db = property(
        lambda self: _column(self._d["forces"]["third_octave"], "level_db")
    )


class TextureResult(_Result):
    """ISO 13473-1 texture depth (``tyre-contact texture``).

    ``mpd``, ``etd``, ``msd_std`` (m); per 100 mm segment ``segment_start``,
    ``segment_msd``, ``segment_valid``; spectrum ``wavelength`` (m), ``level_db``
    (re 1e-6 m).
    """

    mpd = property(lambda self: self._d["mpd"])
    etd = property(lambda self: self._d["etd"])
    msd_std = property(lambda self: self._d["msd_std"])
    valid_segments = property(lambda self: self._d["valid_segments"])
    total_segments = property(lambda self: self._d["total_segments"])
    segments = property(lambda self: list(self._d["segments"]))
    segment_start = property(lambda self: _column(self._d["segments"], "start"))
    segment_msd = property(lambda self: _column(self._d["segments"], "msd"))
    segment_valid = property(lambda self: _column(self._d["segments"], "valid", bool))
    wavelength = property(lambda self: _column(self._d["third_octave"], "wavelength"))
    level_db = property(lambda self: _column(self._d["third_octave"], "level_db"))


def envelope(
    data: Union[Data, "npt.ArrayLike"],
    coarsest: float = 0.2,
    *,
    dx: Optional[float] = None,
    levels: Optional[int] = None,
    segment: Optional[float] = None,
    strip: str = "triple",
    strip_width: float = 0.01,
    envelopes: bool = False,
) -> EnvelopeResult:
    """Peak-envelope decomposition of a profile, or of the centre strip profile of a surface.

    As ``tyre-contact envelope --coarsest C [--levels N] [--segment L] [--strip S]
    [--strip-width D] --json``. ``data`` is a :class:`Profile`, a :class:`Surface`, or a
    1-D array of heights (m) with their spacing ``dx`` (m): ``envelope(z, dx=dx)`` gives
    the result of ``envelope(Profile(z, dx))`` (the same checks and errors) without keeping a
    ``Profile``. ``envelopes=True`` keeps the envelopes of every level.
    """
    run, env = _native.envelope(
        data, coarsest, levels, segment, strip, strip_width, envelopes, dx
    )
    return EnvelopeResult(run, [tuple(e) for e in env])


def pressure(
    data: Data,
    tyre: Optional[Tyre] = None,
    operating_pressure: float = 2e5,
    *,
    model: str = "bearing",
    coarsest: float = 0.2,
    levels: Optional[int] = None,
    strip: str = "triple",
    strip_width: float = 0.01,
    compare_exact: bool = False,
    pressures: Optional[Sequence[float]] = None,
    window: Optional[Tuple[float, float]] = None,
) -> PressureResult:
    """Stiffness and pressure against displacement, the operating point and the fits.

    As ``tyre-contact pressure --json``; ``tyre`` replaces ``--tyre FILE``. A
    ``strip_width`` other than 0.01 m replaces the tyre's, as ``--strip-width``.
    """
    d = _native.pressure(
        data,
        _tyre_json(tyre),
        operating_pressure,
        model,
        coarsest,
        levels,
        strip,
        strip_width,
        compare_exact,
        None if pressures is None else [float(p) for p in pressures],
        window,
    )
    return PressureResult(d)


def exact(
    surface: Surface,
    pressures: Sequence[float] = DEFAULT_PRESSURES,
    *,
    tyre: Optional[Tyre] = None,
    window: Optional[Tuple[float, float]] = None,
) -> ExactResult:
    """Exact elastic contact of the tread on a surface (FFT boundary elements).

    As ``tyre-contact exact --pressures P,P,... [--window LXxLY] --json``.
    """
    d = _native.exact(surface, [float(p) for p in pressures], _tyre_json(tyre), window)
    return ExactResult(d)


def rolling(
    data: Data,
    load: Optional[float] = None,
    speed_kmh: float = 50.0,
    tracks: Optional[int] = None,
    dynamics: Optional[str] = None,
    *,
    tyre: Optional[Tyre] = None,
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
    probes: Sequence[float] = (),
    snapshots: Sequence[float] = (),
    dynamics_dx: float = 1e-3,
    dynamics_dt: Optional[float] = None,
    dynamics_solver: str = "auto",
    dynamics_axle: str = "settled",
) -> RollingResult:
    """Static contact patch and time-varying contact forces of a rolling tyre.

    As ``tyre-contact rolling --json``: ``load`` (N, default 2500) or ``approach`` (m),
    ``speed_kmh`` (``--speed``), ``tracks`` (default floor(b/D)), ``dynamics`` (``"1d"``,
    ``"2d"``, ``"linear"`` or ``None``), the other options as the flags of the same name.
    """
    d = _native.rolling(
        data,
        load,
        speed_kmh,
        tracks,
        dynamics,
        _tyre_json(tyre),
        approach,
        track_seed,
        duration,
        fixed_patch,
        static_contact_stiffness,
        grid_spacing,
        road_law,
        max_steps,
        strip,
        strip_width,
        [float(p) for p in probes],
        [float(t) for t in snapshots],
        dynamics_dx,
        dynamics_dt,
        dynamics_solver,
        dynamics_axle,
    )
    return RollingResult(d)


def texture(
    data: Data,
    preset: str = "iso",
    *,
    spike_alpha: Optional[float] = None,
    slope: Optional[str] = None,
    segment_length: Optional[float] = None,
) -> TextureResult:
    """ISO 13473-1 mean profile depth, texture depth, segments and texture spectrum.

    As ``tyre-contact texture --preset iso|captif --json``. A profile read from a CAPTIF
    file is analysed from its raw scan (plates and dropouts part of the chain), as the
    command does; a surface by its centre row.
    """
    d = _native.texture(data, preset, spike_alpha, slope, segment_length)
    return TextureResult(d)
