"""Tests of the Python package on the repository's fixtures.

`to_dict()` is compared with the JSON that the `tyre-contact` binary prints on the same
input: the binary is `$TYRE_CONTACT_BIN`, else `target/debug/tyre-contact` (built by
`cargo test --workspace`, whose test profile writes there). A missing binary is a failure
that names it, never a skip.
"""

import json
import math
import os
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import tyre_contact as tc

ROOT = pathlib.Path(__file__).resolve().parents[3]
FIXTURES = ROOT / "fixtures"
CAPTIF = FIXTURES / "captif" / "20211011_aylesbury_dec_station_0.dat"
X3P = FIXTURES / "formats" / "x3p-2.x3p"
SDF = FIXTURES / "formats" / "sdf-1.sdf"


def binary() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("TYRE_CONTACT_BIN", ROOT / "target" / "debug" / "tyre-contact"))
    assert path.is_file(), f"the tyre-contact binary {path} is missing: run cargo test or set TYRE_CONTACT_BIN"
    return path


def cli_json(*args: str) -> dict:
    out = subprocess.run(
        [str(binary()), *args, "--json"], check=True, capture_output=True, text=True
    )
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def captif():
    return tc.read(CAPTIF)


# --- reading and arrays -----------------------------------------------------------------


def test_read_captif_profile(captif):
    assert isinstance(captif, tc.Profile)
    # what the reader found, as the command reports it for the same file
    head = cli_json("envelope", "--input", str(CAPTIF))
    assert (captif.dx, len(captif)) == (head["dx"], head["samples"])
    assert captif.dropout_fraction == head["dropout_fraction"] > 0.0
    assert captif.longest_gap == head["longest_gap"]
    assert list(captif.trimmed) == head["trimmed"]
    assert captif.z.size == len(captif)
    assert (captif.z.min(), captif.z.max()) == (head["z_min"], head["z_max"])
    assert captif.length == head["length"]
    np.testing.assert_allclose(np.diff(captif.x), captif.dx, rtol=1e-9)


def test_read_surfaces():
    x3p = tc.read(X3P)
    assert isinstance(x3p, tc.Surface)
    assert x3p.z.shape == (x3p.ny, x3p.nx) == (650, 650)
    sdf = tc.read(SDF)
    assert sdf.z.shape == (sdf.ny, sdf.nx) == (4, 7)


def test_profile_round_trip():
    z = np.sin(np.linspace(0.0, 20.0, 5001)) * 1e-3
    p = tc.Profile(z, 1e-4)
    np.testing.assert_array_equal(p.z, z)
    assert p.dx == 1e-4 and len(p) == z.size and p.name == "array"
    # a list and an int array convert; a strided view is read as its elements
    np.testing.assert_array_equal(tc.Profile(list(z[:10]), 1e-4).z, z[:10])
    np.testing.assert_array_equal(tc.Profile(np.arange(5), 1.0).z, np.arange(5.0))
    np.testing.assert_array_equal(tc.Profile(z[::2], 2e-4).z, z[::2])


def test_surface_round_trip_and_strip():
    rng = np.random.default_rng(7)
    z = rng.normal(0.0, 1e-3, size=(40, 300))
    s = tc.Surface(z, 5e-4, 5e-4)
    np.testing.assert_array_equal(s.z, z)
    assert (s.ny, s.nx, s.dx, s.dy) == (40, 300, 5e-4, 5e-4)
    # the strip profile is the element-wise maximum over the strip's rows: centre
    # y_c = 39 dy / 2 = 9.75 mm; the full strip of D = 10 mm takes the rows with
    # 4.75 mm <= j dy < 14.75 mm (10..29), the single strip the nearest row (19.5 -> 20)
    full = tc.strip(s, "full", 0.01)
    assert len(full) == s.nx and full.dx == s.dx
    np.testing.assert_array_equal(full.z, z[10:30].max(axis=0))
    np.testing.assert_array_equal(tc.strip(s, "single", 0.01).z, z[20])


def test_default_surface_is_the_commands():
    s = tc.default_surface(seed=1)
    assert s.name == "embedded default particulate surface (seed 1)"
    assert s.nx > 100 and s.ny > 10
    other = tc.default_surface(seed=2)
    assert not np.array_equal(s.z, other.z)
    np.testing.assert_array_equal(tc.default_surface(seed=1).z, s.z)


# --- the CLI's JSON on the CAPTIF fixture -------------------------------------------------


def test_envelope_equals_cli(captif):
    r = tc.envelope(captif)
    assert r.to_dict() == cli_json("envelope", "--input", str(CAPTIF))
    # the arrays read the levels: displacement is wbar_0 - wbar_n (eq. 11)
    np.testing.assert_allclose(r.displacement, r.mean_envelope[0] - r.mean_envelope, atol=1e-15)
    # the search interval halves from level to level (q_n = 2^(N - n))
    assert np.all(r.q[:-1] == 2 * r.q[1:]) and r.q[-1] == 1
    assert r.displacement[0] == 0.0
    # the arrays are the JSON's numbers, read from the Rust levels
    levels = r.to_dict()["levels"]
    for key in ("n", "q", "peaks", "contacts", "search_length", "mean_envelope", "step",
                "displacement", "contact_diameter", "mean_interval"):
        column = getattr(r, key)
        assert column.dtype == (np.int64 if key in ("n", "q", "peaks", "contacts") else np.float64)
        np.testing.assert_array_equal(column, [level[key] for level in levels])
    assert (r.dx, r.samples, r["input"]) == (captif.dx, len(captif), str(CAPTIF))


def test_envelope_of_an_array_is_that_of_its_profile(captif):
    # 10 m of the CAPTIF profile's heights, repeated: several 1 m segments
    z = np.tile(captif.z, 1 + int(10.0 / captif.length))
    dx = captif.dx
    from_array = tc.envelope(z, dx=dx)
    from_profile = tc.envelope(tc.Profile(z, dx))
    assert from_array.segments == from_profile.segments > 1
    assert from_array.to_dict() == from_profile.to_dict()
    for key in ("n", "q", "peaks", "contacts", "mean_envelope", "displacement", "mean_interval"):
        np.testing.assert_array_equal(getattr(from_array, key), getattr(from_profile, key))
    # the options reach the run the same way; a strided view and a list are read as their
    # elements
    kw = dict(coarsest=0.05, segment=0.5, envelopes=True)
    a, b = tc.envelope(z[::2], dx=2 * dx, **kw), tc.envelope(tc.Profile(z[::2], 2 * dx), **kw)
    assert a.to_dict() == b.to_dict() and len(a.envelopes) == len(b.envelopes) == a.segments
    for (za, wa), (zb, wb) in zip(a.envelopes, b.envelopes):
        np.testing.assert_array_equal(za, zb)
        np.testing.assert_array_equal(wa, wb)
    short = list(z[:4000])
    assert tc.envelope(short, dx=dx).to_dict() == tc.envelope(tc.Profile(short, dx)).to_dict()
    # the array is read, not kept or changed
    before = z.copy()
    tc.envelope(z, dx=dx)
    np.testing.assert_array_equal(z, before)
    # the same errors, with the same messages
    bad = z.copy()
    bad[1234] = np.nan
    for args in ((bad, dx), (z, -dx), (z, float("nan")), (z[:10], dx), ([], dx)):
        with pytest.raises(tc.InputError) as from_array:
            tc.envelope(args[0], dx=args[1])
        with pytest.raises(tc.InputError) as from_profile:
            tc.envelope(tc.Profile(*args))
        assert str(from_array.value) == str(from_profile.value)


def test_pressure_equals_cli(captif):
    r = tc.pressure(captif)
    assert r.to_dict() == cli_json("pressure", "--input", str(CAPTIF))
    # the secant stiffness is the operating pressure over its displacement (eq. 14)
    op = r.operating_point
    assert op["pressure"] == 2e5
    assert r.secant_stiffness == pytest.approx(2e5 / op["displacement"], rel=1e-12)
    assert np.all(np.diff(r.curve_pressure) >= 0)


def test_pressure_paper_model_and_tyre(captif):
    tyre = tc.Tyre(youngs_modulus=4e6)
    r = tc.pressure(captif, tyre=tyre, model="paper")
    with_file = cli_json("pressure", "--input", str(CAPTIF), "--model", "paper", "--tyre", str(tyre_file(tyre)))
    assert r.to_dict() == with_file
    # tread stiffness E/h follows the modulus
    assert r.k_tread == pytest.approx(4e6 / tyre.tread_depth, rel=1e-12)


def tyre_file(tyre: tc.Tyre) -> pathlib.Path:
    path = pathlib.Path(os.environ.get("PYTEST_TMP", "/tmp")) / f"tyre-{os.getpid()}.json"
    path.write_text(json.dumps(tyre.to_dict()))
    return path


def test_rolling_equals_cli(captif):
    r = tc.rolling(captif, tracks=2, duration=0.01)
    assert r.to_dict() == cli_json(
        "rolling", "--input", str(CAPTIF), "--tracks", "2", "--duration", "0.01"
    )
    # the static patch carries the wheel load: b * integral(p dx) = F
    b = tc.Tyre().width
    load = b * np.trapz(r.static_pressure, r.x) if hasattr(np, "trapz") else b * np.trapezoid(r.static_pressure, r.x)
    assert load == pytest.approx(2500.0, rel=0.02)
    assert r.per_track.shape[0] == 2 and r.total.size == r.time.size


def test_texture_equals_cli(captif):
    for preset in ("iso", "captif"):
        r = tc.texture(captif, preset)
        assert r.to_dict() == cli_json("texture", "--input", str(CAPTIF), "--preset", preset)
        valid = r.segment_msd[r.segment_valid]
        assert r.valid_segments == valid.size
        assert r.mpd == pytest.approx(valid.mean(), rel=1e-9)
        # ETD = 0.2 mm + 0.8 MPD (ISO 13473-1)
        assert r.etd == pytest.approx(2e-4 + 0.8 * r.mpd, rel=1e-9)


# --- the other commands -------------------------------------------------------------------


def test_exact_on_a_window_equals_cli():
    x3p = tc.read(X3P)
    lx, ly = x3p.nx * x3p.dx / 4, x3p.ny * x3p.dy / 4
    r = tc.exact(x3p, [1e5, 1e6], window=(lx, ly))
    assert r.to_dict() == cli_json(
        "exact", "--input", str(X3P), "--pressures", "100000,1000000", "--window", f"{lx!r}x{ly!r}"
    )
    assert np.all(np.diff(r.contact_fraction) > 0) and np.all(np.diff(r.approach) > 0)


def test_envelope_of_a_surface_and_envelopes():
    s = tc.default_surface()
    r = tc.envelope(s, envelopes=True)
    assert r.to_dict() == cli_json("envelope")
    assert len(r.envelopes) == 1
    z, w = r.envelopes[0]
    assert w.shape == (r.n.size, z.size)
    # the mean envelope of each level is the mean of its envelope
    np.testing.assert_allclose(w.mean(axis=1), r.mean_envelope, rtol=1e-9, atol=1e-12)


def test_texture_of_array_profile_matches_read_csv(tmp_path):
    z = 1e-3 * np.sin(2 * np.pi * np.arange(20000) * 1e-4 / 0.02)
    path = tmp_path / "p.csv"
    path.write_text("\n".join(repr(float(v)) for v in z) + "\n")
    read = tc.read(path, dx=1e-4)
    np.testing.assert_array_equal(read.z, z)
    from_file = tc.texture(read)
    from_array = tc.texture(tc.Profile(z, 1e-4))
    assert from_file.to_dict() == from_array.to_dict()
    # a sine of amplitude A has MSD close to A (peak minus mean) on 100 mm segments
    assert from_array.mpd == pytest.approx(1e-3, rel=0.05)


def test_gil_released_threads_give_the_same():
    p = tc.strip(tc.default_surface(), "triple", 0.01)
    results = [None] * 3

    def work(k):
        results[k] = tc.envelope(p).to_dict()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == results[1] == results[2] == tc.envelope(p).to_dict()


# --- bad arguments ------------------------------------------------------------------------


def test_bad_arguments_raise():
    p = tc.Profile(np.zeros(20), 1e-3)
    with pytest.raises(tc.InputError, match="dx"):
        tc.Profile(np.zeros(10), -1.0)
    with pytest.raises(tc.InputError):
        tc.Profile([1.0, float("nan")], 1e-3)
    with pytest.raises(tc.InputError):
        tc.Profile([], 1e-3)
    with pytest.raises(tc.InputError):
        tc.Surface(np.zeros((0, 3)), 1e-3, 1e-3)
    with pytest.raises(TypeError, match="dx"):
        tc.envelope(np.zeros(100))
    with pytest.raises(TypeError, match="dx"):
        tc.envelope(p, dx=1e-3)
    with pytest.raises(TypeError, match="1-D array"):
        tc.envelope(np.zeros((10, 10)), dx=1e-3)
    with pytest.raises(TypeError):
        tc.envelope("profile.csv", dx=1e-3)
    with pytest.raises(tc.InputError):
        tc.envelope(np.zeros(20), dx=1e-3)  # too short to be a road
    with pytest.raises(tc.InputError):
        tc.envelope(p)  # too short to be a road
    with pytest.raises(tc.InputError, match="strip"):
        tc.envelope(tc.default_surface(), strip="double")
    with pytest.raises(tc.InputError, match="preset"):
        tc.texture(p, preset="astm")
    with pytest.raises(tc.InputError, match="operating-pressure"):
        tc.pressure(tc.default_surface(), operating_pressure=-1.0)
    with pytest.raises(tc.InputError, match="speed"):
        tc.rolling(tc.default_surface(), speed_kmh=0.0)
    with pytest.raises(tc.InputError):
        tc.rolling(tc.default_surface(), speed_kmh=1000.0)
    with pytest.raises(tc.InputError, match="tracks"):
        tc.rolling(tc.default_surface(), tracks=0)
    with pytest.raises(tc.InputError, match="profile"):
        tc.exact(p)
    with pytest.raises(tc.InputError):
        tc.Tyre(no_such_field=1.0)
    with pytest.raises(tc.InputError):
        tc.Tyre(youngs_modulus=-5.0)
    with pytest.raises(tc.InputError, match="strip needs a surface"):
        tc.strip(p)


def test_errors_are_the_clis_lines(tmp_path):
    missing = tmp_path / "missing.csv"
    with pytest.raises(tc.ReadError) as e:
        tc.read(missing)
    assert isinstance(e.value, OSError)
    out = subprocess.run(
        [str(binary()), "envelope", "--input", str(missing)], capture_output=True, text=True
    )
    assert out.returncode == 2
    assert out.stderr.strip() == "error: " + str(e.value)
    bad = FIXTURES / "malformed" / "bad-number.csv"
    with pytest.raises(tc.InputError) as e:
        tc.read(bad)
    assert isinstance(e.value, ValueError)
    out = subprocess.run(
        [str(binary()), "envelope", "--input", str(bad)], capture_output=True, text=True
    )
    assert out.stderr.strip() == "error: " + str(e.value)


def test_malformed_fixtures_raise_not_panic():
    for path in sorted((FIXTURES / "malformed").iterdir()):
        try:
            data = tc.read(path)
        except (tc.InputError, tc.ReadError):
            continue
        # what reads must then analyse or raise a typed error
        for f in (tc.envelope, tc.texture):
            try:
                f(data)
            except tc.InputError:
                pass


def test_non_finite_parameters_raise():
    s = tc.default_surface()
    for v in (float("nan"), float("inf"), 0.0, -0.2):
        with pytest.raises(tc.InputError):
            tc.envelope(s, coarsest=v)
    with pytest.raises(tc.InputError):
        tc.envelope(s, strip_width=float("nan"))
    with pytest.raises(tc.InputError):
        tc.exact(s, [float("nan")])
    assert math.isfinite(tc.envelope(s).mean_envelope[0])
