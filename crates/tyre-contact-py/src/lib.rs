//! # tyre-contact-py
//! The extension module `tyre_contact._native` of the Python package `tyre_contact`: the
//! chain of the `tyre-contact` command (read, strip profile, envelope decomposition, pressure
//! law, exact contact, rolling forces, texture) on numpy arrays.
//!
//! Every computation calls the function of [`tyre_contact::cli`] that the command calls.
//! `pressure`, `exact`, `rolling` and `texture` return that function's JSON object (the
//! command's `--json` output) as a Python `dict`; the pure-Python layer
//! (`python/tyre_contact/__init__.py`) wraps it in result classes whose array attributes are
//! read from that `dict`, so `to_dict()` is the command's JSON by construction. `envelope`
//! returns the Rust run itself (`EnvelopeRun`): its level arrays are built from the Rust
//! levels, and the JSON object (the same function as the command's) only when `to_dict()`
//! asks for it.
//!
//! The boundary:
//! - errors are `tyre_contact.InputError` (a `ValueError`) or, when the cause is a file
//!   system error, `tyre_contact.ReadError` (an `OSError`), with the command's one-line
//!   message (the chain of causes joined by `": "`);
//! - the computations run with the GIL released ([`Python::detach`]);
//! - arrays come in through numpy with one copy into the profile (a `memcpy` for a
//!   contiguous float64 array, made while the GIL is held), checked once; `envelope` takes a
//!   1-D array with `dx` directly, as `Profile(z, dx)` would hold it. Arrays go out as new
//!   numpy arrays.
//!
//! The overhead of the binding over the Rust program it wraps is measured on the envelope of
//! a 10^6-sample profile against `rust_envelope_seconds` (see the package README).

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use profile_core::read::{MeasuredProfile, SurfaceData};
use profile_core::strip::StripVariant;
use profile_core::{Profile as CoreProfile, ProfileError, Surface as CoreSurface};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use tyre_contact::cli;
use tyre_contact::contact_mech::{PressureModel, TyreParams};
use tyre_contact::envelope::Level;
use tyre_contact::input::{FormatArg, InputArgs, LoadedInput, UnitsArg};

create_exception!(
    tyre_contact,
    InputError,
    PyValueError,
    "Bad input data or parameter: the message is the tyre-contact command's one-line error."
);
create_exception!(
    tyre_contact,
    ReadError,
    PyOSError,
    "A file that cannot be read: the message is the tyre-contact command's one-line error."
);

/// The Python exception of a chain of errors: `ReadError` when a file system error is among
/// the causes, else `InputError`; the message is the command's line without `error: `.
fn py_err(e: anyhow::Error) -> PyErr {
    let message = format!("{e:#}").replace('\n', " ");
    let io = e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some()
            || matches!(
                c.downcast_ref::<ProfileError>(),
                Some(ProfileError::Io { .. } | ProfileError::Write { .. })
            )
    });
    if io {
        ReadError::new_err(message)
    } else {
        InputError::new_err(message)
    }
}

fn input_err(message: String) -> PyErr {
    InputError::new_err(message)
}

/// A `clap` value of a string argument, or the error naming the argument and the choices.
fn choice<T: clap::ValueEnum>(name: &str, value: &str) -> PyResult<T> {
    T::from_str(value, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|p| p.get_name().to_string())
            .collect();
        input_err(format!(
            "invalid {name} {value:?}: expected one of {}",
            names.join(", ")
        ))
    })
}

fn strip_variant(value: &str) -> PyResult<StripVariant> {
    value
        .parse()
        .map_err(|e: String| input_err(format!("strip: {e}")))
}

/// Tyre parameters from the JSON text of `tyre_contact.Tyre` (fields not named keep the
/// paper's defaults), validated; the defaults without it.
fn tyre_of(json: Option<&str>) -> PyResult<TyreParams> {
    match json {
        None => Ok(TyreParams::default()),
        Some(text) => {
            TyreParams::from_json_str(text).map_err(|e| input_err(format!("tyre parameters: {e}")))
        }
    }
}

/// A JSON value as the Python object `json.loads` makes of it (floats round-trip exactly).
fn to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| input_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The data a `Profile` or `Surface` holds: the loaded input and the reading options
/// (`input` the file it was read from, `None` when made in memory).
#[derive(Debug, Clone)]
struct Data {
    loaded: LoadedInput,
    read: InputArgs,
}

impl Data {
    fn in_memory(name: String, data: SurfaceData) -> Self {
        Self {
            loaded: LoadedInput { name, data },
            read: InputArgs::default(),
        }
    }

    /// The reading options with the strip of a surface.
    fn input_args(&self, strip: &str, strip_width: f64) -> PyResult<InputArgs> {
        Ok(InputArgs {
            strip: strip_variant(strip)?,
            strip_width,
            ..self.read.clone()
        })
    }
}

/// A road profile: heights `z` (m) at spacing `dx` (m) along the travel direction.
///
/// `Profile(z, dx, name="array")` copies `z` (any 1-D array-like of numbers) into the
/// profile; `read(path)` of a profile file returns one with what the reader found
/// (`dropout_fraction`, `longest_gap`, `trimmed`).
#[pyclass(module = "tyre_contact", frozen)]
struct Profile {
    data: Arc<Data>,
}

impl Profile {
    fn measured(&self) -> &MeasuredProfile {
        match &self.data.loaded.data {
            SurfaceData::Profile(m) => m,
            SurfaceData::Surface(_) => unreachable!("a Profile holds a profile"),
        }
    }
}

#[pymethods]
impl Profile {
    #[new]
    #[pyo3(signature = (z, dx, name = None))]
    fn new(
        py: Python<'_>,
        z: PyArrayLike1<'_, f64, AllowTypeChange>,
        dx: f64,
        name: Option<String>,
    ) -> PyResult<Self> {
        let z = heights_of(&z)?;
        let profile = py.detach(|| core_profile(dx, z))?;
        Ok(Self::of(name.unwrap_or_else(|| "array".into()), profile))
    }

    /// Heights (m), a new array.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.measured().profile.z)
    }

    /// Sample spacing (m).
    #[getter]
    fn dx(&self) -> f64 {
        self.measured().profile.dx
    }

    /// Positions of the samples (m) from the first.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let p = &self.measured().profile;
        PyArray1::from_vec(py, (0..p.len()).map(|r| p.x(r)).collect())
    }

    /// Position of the first sample in the file's coordinates (m).
    #[getter]
    fn x0(&self) -> f64 {
        self.measured().x0
    }

    /// Fraction of the samples that were dropouts, filled by the reader (0..1).
    #[getter]
    fn dropout_fraction(&self) -> f64 {
        self.measured().dropout_fraction
    }

    /// Longest filled dropout gap (m).
    #[getter]
    fn longest_gap(&self) -> f64 {
        self.measured().longest_gap
    }

    /// The plate-trimmed x range analysed (m), or `None`.
    #[getter]
    fn trimmed(&self) -> Option<(f64, f64)> {
        self.measured().trimmed
    }

    /// The file it was read from, or the name given.
    #[getter]
    fn name(&self) -> String {
        self.data.loaded.name.clone()
    }

    /// Length `(R - 1) dx` (m).
    #[getter]
    fn length(&self) -> f64 {
        self.measured().profile.length()
    }

    /// A one-line description (the command's `input:` line).
    fn describe(&self) -> String {
        self.data.loaded.describe()
    }

    fn __len__(&self) -> usize {
        self.measured().profile.len()
    }

    fn __repr__(&self) -> String {
        format!("Profile({}: {})", self.data.loaded.name, self.describe())
    }
}

impl Profile {
    fn of(name: String, profile: CoreProfile) -> Self {
        Self {
            data: Arc::new(profile_data(name, profile)),
        }
    }
}

/// The heights of a 1-D array: one copy (a `memcpy` when the array is contiguous float64),
/// made while the GIL is held so that no Python thread writes to them during it.
fn heights_of(z: &PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<Vec<f64>> {
    let z = match z.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => z.as_array().iter().copied().collect(),
    };
    if z.is_empty() {
        return Err(input_err("Profile: z has no samples".into()));
    }
    Ok(z)
}

/// The profile of heights `z` at spacing `dx`, checked once (`dx` positive and finite, every
/// height finite): the error of `Profile(z, dx)`.
fn core_profile(dx: f64, z: Vec<f64>) -> PyResult<CoreProfile> {
    CoreProfile::new(dx, z).map_err(|e| input_err(format!("Profile: {e}")))
}

/// The data of a profile made in memory (no dropouts, no trimming).
fn profile_data(name: String, profile: CoreProfile) -> Data {
    let m = MeasuredProfile {
        profile,
        x0: 0.0,
        dropout_fraction: 0.0,
        longest_gap: 0.0,
        trimmed: None,
    };
    Data::in_memory(name, SurfaceData::Profile(m))
}

/// An areal surface: heights `z[j, i]` (m), row `j` across the travel direction (spacing
/// `dy`), column `i` along it (spacing `dx`).
///
/// `Surface(z, dx, dy, name="array")` copies `z` (a 2-D array-like of numbers).
#[pyclass(module = "tyre_contact", frozen)]
struct Surface {
    data: Arc<Data>,
}

impl Surface {
    fn surface(&self) -> &CoreSurface {
        match &self.data.loaded.data {
            SurfaceData::Surface(s) => s,
            SurfaceData::Profile(_) => unreachable!("a Surface holds a surface"),
        }
    }
}

#[pymethods]
impl Surface {
    #[new]
    #[pyo3(signature = (z, dx, dy, name = None))]
    fn new(
        z: PyArrayLike2<'_, f64, AllowTypeChange>,
        dx: f64,
        dy: f64,
        name: Option<String>,
    ) -> PyResult<Self> {
        let z = z.as_array().to_owned();
        if z.is_empty() {
            return Err(input_err("Surface: z has no samples".into()));
        }
        let s = CoreSurface::new(dx, dy, z).map_err(|e| input_err(format!("Surface: {e}")))?;
        let name = name.unwrap_or_else(|| "array".into());
        Ok(Self {
            data: Arc::new(Data::in_memory(name, SurfaceData::Surface(s))),
        })
    }

    /// Heights (m), `ny` rows by `nx` columns, a new array.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        PyArray2::from_owned_array(py, self.surface().z.clone())
    }

    /// Spacing along travel, between columns (m).
    #[getter]
    fn dx(&self) -> f64 {
        self.surface().dx
    }

    /// Spacing across travel, between rows (m).
    #[getter]
    fn dy(&self) -> f64 {
        self.surface().dy
    }

    /// Columns (samples along travel).
    #[getter]
    fn nx(&self) -> usize {
        self.surface().nx()
    }

    /// Rows (profiles across travel).
    #[getter]
    fn ny(&self) -> usize {
        self.surface().ny()
    }

    /// A surface has no dropouts (0.0), as in the command's output.
    #[getter]
    fn dropout_fraction(&self) -> f64 {
        0.0
    }

    /// The file it was read from, or the name given.
    #[getter]
    fn name(&self) -> String {
        self.data.loaded.name.clone()
    }

    /// A one-line description (the command's `input:` line).
    fn describe(&self) -> String {
        self.data.loaded.describe()
    }

    fn __repr__(&self) -> String {
        format!("Surface({}: {})", self.data.loaded.name, self.describe())
    }
}

/// The data of a `Profile` or `Surface` argument.
fn data_of(obj: &Bound<'_, PyAny>) -> PyResult<Arc<Data>> {
    if let Ok(p) = obj.extract::<PyRef<'_, Profile>>() {
        return Ok(p.data.clone());
    }
    if let Ok(s) = obj.extract::<PyRef<'_, Surface>>() {
        return Ok(s.data.clone());
    }
    Err(PyTypeError::new_err(format!(
        "expected a tyre_contact.Profile or tyre_contact.Surface, got {}",
        obj.get_type().name()?
    )))
}

/// A `Profile` or `Surface` object of loaded data.
fn wrap(py: Python<'_>, data: Data) -> PyResult<Bound<'_, PyAny>> {
    let is_profile = matches!(data.loaded.data, SurfaceData::Profile(_));
    let data = Arc::new(data);
    if is_profile {
        Ok(Bound::new(py, Profile { data })?.into_any())
    } else {
        Ok(Bound::new(py, Surface { data })?.into_any())
    }
}

/// Reads a profile or surface file (formats of `tyre-contact --format`), as `--input`.
#[pyfunction]
#[pyo3(signature = (path, format = "auto", units = "m", dx = None, dy = None, max_gap = 0.01, max_dropouts = 0.2))]
fn read<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: &str,
    units: &str,
    dx: Option<f64>,
    dy: Option<f64>,
    max_gap: f64,
    max_dropouts: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let args = InputArgs {
        input: Some(path),
        format: choice::<FormatArg>("format", format)?,
        units: choice::<UnitsArg>("units", units)?,
        dx,
        dy,
        max_gap,
        max_dropouts,
        ..InputArgs::default()
    };
    let loaded = py.detach(|| args.load()).map_err(|e| {
        // The reader's error names the file; a file that cannot be opened is an OSError.
        let unreadable = args
            .input
            .as_deref()
            .is_some_and(|p| std::fs::File::open(p).is_err());
        if unreadable {
            ReadError::new_err(format!("{e:#}").replace('\n', " "))
        } else {
            py_err(e)
        }
    })?;
    wrap(py, Data { loaded, read: args })
}

/// The embedded default particulate surface (the command's input without `--input`).
#[pyfunction]
#[pyo3(signature = (seed = 1))]
fn default_surface(py: Python<'_>, seed: u64) -> PyResult<Bound<'_, PyAny>> {
    let args = InputArgs {
        seed,
        ..InputArgs::default()
    };
    let loaded = py.detach(|| args.load()).map_err(py_err)?;
    wrap(py, Data { loaded, read: args })
}

/// The strip profile of the centre strip of a surface (`docs/method.md`, section 1).
#[pyfunction]
#[pyo3(signature = (surface, variant = "triple", width = 0.01))]
fn strip(
    py: Python<'_>,
    surface: &Bound<'_, PyAny>,
    variant: &str,
    width: f64,
) -> PyResult<Profile> {
    let data = data_of(surface)?;
    if !matches!(data.loaded.data, SurfaceData::Surface(_)) {
        return Err(input_err(format!(
            "{}: strip needs a surface, and this input is a profile",
            data.loaded.name
        )));
    }
    let v = strip_variant(variant)?;
    let p = py
        .detach(|| data.loaded.analysis_profile(v, width))
        .map_err(py_err)?;
    Ok(Profile::of(
        format!("{}: {v} strip of width {width} m", data.loaded.name),
        p,
    ))
}

/// What `envelope` analyses: a `Profile` or `Surface`, or the heights of a 1-D array with
/// their spacing, made into the profile `Profile(z, dx)` would hold (checked once, inside the
/// call).
enum EnvelopeInput {
    Data(Arc<Data>),
    Heights { z: Vec<f64>, dx: f64 },
}

impl EnvelopeInput {
    fn of(obj: &Bound<'_, PyAny>, dx: Option<f64>) -> PyResult<Self> {
        if obj.is_instance_of::<Profile>() || obj.is_instance_of::<Surface>() {
            if dx.is_some() {
                return Err(PyTypeError::new_err(
                    "dx is given with an array of heights, not with a Profile or Surface",
                ));
            }
            return Ok(Self::Data(data_of(obj)?));
        }
        let Ok(z) = obj.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() else {
            return Err(PyTypeError::new_err(format!(
                "expected a tyre_contact.Profile, a tyre_contact.Surface or a 1-D array of heights, got {}",
                obj.get_type().name()?
            )));
        };
        let Some(dx) = dx else {
            return Err(PyTypeError::new_err(
                "an array of heights needs its sample spacing: envelope(z, dx=...)",
            ));
        };
        Ok(Self::Heights {
            z: heights_of(&z)?,
            dx,
        })
    }

    /// The loaded data, made from the heights when they were given (without the GIL).
    fn loaded(self) -> PyResult<Arc<Data>> {
        match self {
            Self::Data(d) => Ok(d),
            Self::Heights { z, dx } => {
                Ok(Arc::new(profile_data("array".into(), core_profile(dx, z)?)))
            }
        }
    }
}

/// The result of `envelope`: the in-memory run of `tyre-contact envelope` without the heights
/// (the profile analysed and the segments' copies are freed inside the call). The level
/// arrays are read from its levels; the command's JSON object is built only when asked for.
#[pyclass(module = "tyre_contact._native", frozen)]
struct EnvelopeRun {
    run: cli::envelope::InMemory,
    input: String,
}

#[pymethods]
impl EnvelopeRun {
    /// A column of the per-level table (the JSON's `levels`, the mean across segments when
    /// there are several): int64 for `n`, `q`, `peaks`, `contacts`, float64 (SI units) for
    /// `search_length`, `mean_envelope`, `step`, `displacement`, `contact_diameter`,
    /// `mean_interval`.
    fn level<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let levels = &self.run.decomposition.mean;
        let count = |f: fn(&Level) -> usize| {
            PyArray1::from_iter(py, levels.iter().map(|l| f(l) as i64)).into_any()
        };
        let length =
            |f: fn(&Level) -> f64| PyArray1::from_iter(py, levels.iter().map(f)).into_any();
        Ok(match key {
            "n" => count(|l| l.n),
            "q" => count(|l| l.q),
            "peaks" => count(|l| l.peaks),
            "contacts" => count(|l| l.contacts),
            "search_length" => length(|l| l.search_length),
            "mean_envelope" => length(|l| l.mean_envelope),
            "step" => length(|l| l.step),
            "displacement" => length(|l| l.displacement),
            "contact_diameter" => length(|l| l.contact_diameter),
            "mean_interval" => length(|l| l.mean_interval),
            _ => return Err(PyKeyError::new_err(key.to_string())),
        })
    }

    /// The command's `--json` object as JSON text (built on each call).
    fn json_text(&self) -> PyResult<String> {
        serde_json::to_string(&self.run.json()).map_err(|e| input_err(e.to_string()))
    }

    /// Sample spacing (m).
    #[getter]
    fn dx(&self) -> f64 {
        self.run.profile.dx
    }

    /// Samples analysed.
    #[getter]
    fn samples(&self) -> usize {
        self.run
            .decomposition
            .segments
            .iter()
            .map(|s| s.samples)
            .sum()
    }

    /// Segment length used (m).
    #[getter]
    fn segment_length(&self) -> f64 {
        self.run.decomposition.segment_length
    }

    /// Number of segments.
    #[getter]
    fn segments(&self) -> usize {
        self.run.decomposition.segments.len()
    }

    /// The input's name (the JSON's `input`).
    #[getter]
    fn input(&self) -> String {
        self.input.clone()
    }
}

/// The envelopes kept by a run, one `(z, w)` a segment: the analysed heights and the
/// envelopes (levels by samples).
type Envelopes = Vec<(Vec<f64>, Vec<Vec<f64>>)>;

/// `tyre-contact envelope` on a `Profile`, a `Surface` or a 1-D array of heights with `dx`:
/// the run (levels, and the `--json` object on request), and with `keep_envelopes` the
/// analysed heights and the envelopes of every segment.
#[pyfunction]
#[pyo3(signature = (data, coarsest = 0.2, levels = None, segment = None, strip = "triple", strip_width = 0.01, keep_envelopes = false, dx = None))]
fn envelope<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    coarsest: f64,
    levels: Option<usize>,
    segment: Option<f64>,
    strip: &str,
    strip_width: f64,
    keep_envelopes: bool,
    dx: Option<f64>,
) -> PyResult<(EnvelopeRun, Vec<Bound<'py, PyAny>>)> {
    let input = EnvelopeInput::of(data, dx)?;
    let strip = strip_variant(strip)?;
    let (run, segments) = py.detach(|| {
        let data = input.loaded()?;
        let args = cli::envelope::Args {
            input: InputArgs {
                strip,
                strip_width,
                ..data.read.clone()
            },
            coarsest,
            levels,
            segment,
            json: true,
            jsonl: false,
            stream: false,
        };
        let mut run =
            cli::envelope::in_memory(&args, &data.loaded, keep_envelopes).map_err(py_err)?;
        // Only the levels are kept: free the copies of the heights the run made (the
        // profile analysed and every segment's), unless their envelopes were asked for.
        run.profile.z = Vec::new();
        let segments: Envelopes = run
            .decomposition
            .segments
            .iter_mut()
            .filter_map(|s| {
                let z = std::mem::take(&mut s.z);
                s.envelopes.take().map(|e| (z, e))
            })
            .collect();
        let input = data.loaded.name.clone();
        PyResult::Ok((EnvelopeRun { run, input }, segments))
    })?;
    let mut out = Vec::with_capacity(segments.len());
    for (z, e) in segments {
        let z = PyArray1::from_vec(py, z).into_any();
        let e = PyArray2::from_vec2(py, &e)
            .map_err(|e| input_err(format!("envelopes: {e}")))?
            .into_any();
        out.push(pyo3::types::PyTuple::new(py, [z, e])?.into_any());
    }
    Ok((run, out))
}

/// `tyre-contact pressure`: the `--json` object.
#[pyfunction]
#[pyo3(signature = (data, tyre = None, operating_pressure = 2e5, model = "bearing", coarsest = 0.2, levels = None, strip = "triple", strip_width = 0.01, compare_exact = false, pressures = None, window = None))]
fn pressure<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    tyre: Option<&str>,
    operating_pressure: f64,
    model: &str,
    coarsest: f64,
    levels: Option<usize>,
    strip: &str,
    strip_width: f64,
    compare_exact: bool,
    pressures: Option<Vec<f64>>,
    window: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyAny>> {
    let data = data_of(data)?;
    let model: PressureModel = model
        .parse()
        .map_err(|e: String| input_err(format!("model: {e}")))?;
    let args = cli::pressure::Args {
        input: data.input_args(strip, strip_width)?,
        tyre: None,
        operating_pressure,
        model,
        coarsest,
        levels,
        compare_exact,
        pressures: pressures_text(pressures.as_deref()),
        window: window.map(|(lx, ly)| format!("{lx}x{ly}")),
        json: true,
    };
    let tyre = cli::pressure::with_strip_width(&args, tyre_of(tyre)?).map_err(py_err)?;
    let json = py
        .detach(|| cli::pressure::compute(&args, tyre, &data.loaded).map(|c| c.json()))
        .map_err(py_err)?;
    to_py(py, &json)
}

/// Pressures as `--pressures` text (`{}` of an f64 reads back as the same number).
fn pressures_text(pressures: Option<&[f64]>) -> String {
    match pressures {
        None => cli::exact::DEFAULT_PRESSURES.to_string(),
        Some(p) => p
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(","),
    }
}

/// `tyre-contact exact`: the `--json` object.
#[pyfunction]
#[pyo3(signature = (surface, pressures = None, tyre = None, window = None))]
fn exact<'py>(
    py: Python<'py>,
    surface: &Bound<'py, PyAny>,
    pressures: Option<Vec<f64>>,
    tyre: Option<&str>,
    window: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyAny>> {
    let data = data_of(surface)?;
    let tyre = tyre_of(tyre)?;
    let pressures =
        cli::exact::parse_pressures(&pressures_text(pressures.as_deref())).map_err(py_err)?;
    let window = window.map(|(lx, ly)| format!("{lx}x{ly}"));
    let json = py
        .detach(|| {
            let (curve, s) =
                cli::exact::solve(&data.loaded, window.as_deref(), &pressures, tyre.e_star())?;
            anyhow::Ok(cli::exact::json_of(&data.loaded.name, &curve, &s))
        })
        .map_err(py_err)?;
    to_py(py, &json)
}

/// `tyre-contact rolling`: the `--json` object.
#[pyfunction]
#[pyo3(signature = (
    data, load = None, speed_kmh = 50.0, tracks = None, dynamics = None, tyre = None,
    approach = None, track_seed = 1, duration = None, fixed_patch = false,
    static_contact_stiffness = None, grid_spacing = 2.5e-4, road_law = "consistent",
    max_steps = None, strip = "triple", strip_width = 0.01, probes = Vec::new(),
    snapshots = Vec::new(), dynamics_dx = 1e-3, dynamics_dt = None, dynamics_solver = "auto",
    dynamics_axle = "settled",
))]
fn rolling<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    load: Option<f64>,
    speed_kmh: f64,
    tracks: Option<usize>,
    dynamics: Option<&str>,
    tyre: Option<&str>,
    approach: Option<f64>,
    track_seed: u64,
    duration: Option<f64>,
    fixed_patch: bool,
    static_contact_stiffness: Option<f64>,
    grid_spacing: f64,
    road_law: &str,
    max_steps: Option<u64>,
    strip: &str,
    strip_width: f64,
    probes: Vec<f64>,
    snapshots: Vec<f64>,
    dynamics_dx: f64,
    dynamics_dt: Option<f64>,
    dynamics_solver: &str,
    dynamics_axle: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let data = data_of(data)?;
    if load.is_some() && approach.is_some() {
        return Err(input_err(
            "rolling: give either load or approach, not both".into(),
        ));
    }
    let args = cli::rolling::Args {
        input: data.input_args(strip, strip_width)?,
        tyre: None,
        load,
        approach,
        speed: speed_kmh,
        tracks,
        track_seed,
        duration,
        fixed_patch,
        static_contact_stiffness,
        grid_spacing,
        force_dx: None,
        json: true,
        out: None,
        road_law: choice("road_law", road_law)?,
        max_steps: max_steps.unwrap_or(tyre_contact::tyre_fd::limits::DEFAULT_MAX_STEPS),
        dynamics: cli::dynamics::DynamicsArgs {
            dynamics: dynamics.map(|d| choice("dynamics", d)).transpose()?,
            probe: probes,
            snapshot: snapshots,
            dynamics_dx,
            dynamics_dt,
            dynamics_solver: choice("dynamics_solver", dynamics_solver)?,
            dynamics_axle: choice("dynamics_axle", dynamics_axle)?,
        },
    };
    let tyre = tyre_of(tyre)?;
    let json = py
        .detach(|| cli::rolling::compute(&args, tyre, &data.loaded, false).map(|r| r.json()))
        .map_err(py_err)?;
    to_py(py, &json)
}

/// `tyre-contact texture`: the `--json` object.
#[pyfunction]
#[pyo3(signature = (data, preset = "iso", spike_alpha = None, slope = None, segment_length = None))]
fn texture<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    preset: &str,
    spike_alpha: Option<f64>,
    slope: Option<&str>,
    segment_length: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let data = data_of(data)?;
    let args = cli::texture::Args {
        input: data.read.clone(),
        preset: choice("preset", preset)?,
        spike_alpha,
        slope: slope.map(|s| choice("slope", s)).transpose()?,
        segment_length,
        json: true,
        stream: false,
    };
    let params = cli::texture::params_of(&args);
    let json = py
        .detach(|| {
            cli::texture::in_memory(&args, params, Some(&data.loaded))
                .map(|(_, _, r)| cli::texture::json(&r))
        })
        .map_err(py_err)?;
    to_py(py, &json)
}

/// Seconds per call of what a Rust program does for `envelope` with the same data, the
/// median of `repeats` calls: the reference that the binding's overhead is measured against
/// (package README).
///
/// - `data` a 1-D array of heights with `dx`: the Rust program holds the heights as a slice
///   (`&[f64]`, copied from the array once before the timing); one call builds the profile
///   from it (`Profile::new(dx, z.to_vec())`, its checks, the `LoadedInput`), runs
///   `cli::envelope::in_memory` (the decomposition and the result structure the binding
///   returns) and drops it all. Compare with `envelope(z, dx=dx)` or
///   `envelope(Profile(z, dx))`.
/// - `data` a `Profile` or `Surface`: the profile is loaded already; one call is
///   `cli::envelope::in_memory` on it and the drop of its result. Compare with
///   `envelope(p)`.
#[pyfunction]
#[pyo3(signature = (data, repeats = 5, coarsest = 0.2, dx = None))]
fn rust_envelope_seconds(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    repeats: usize,
    coarsest: f64,
    dx: Option<f64>,
) -> PyResult<f64> {
    let input = EnvelopeInput::of(data, dx)?;
    let args = cli::envelope::Args {
        input: InputArgs::default(),
        coarsest,
        levels: None,
        segment: None,
        json: true,
        jsonl: false,
        stream: false,
    };
    let call = |loaded: &LoadedInput| -> PyResult<()> {
        let run = cli::envelope::in_memory(&args, loaded, false).map_err(py_err)?;
        drop(std::hint::black_box(run));
        Ok(())
    };
    let mut times = py.detach(|| {
        (0..repeats.max(1))
            .map(|_| {
                let start = std::time::Instant::now();
                match &input {
                    EnvelopeInput::Data(data) => call(&data.loaded)?,
                    EnvelopeInput::Heights { z, dx } => {
                        let z: &[f64] = std::hint::black_box(z);
                        let profile = CoreProfile::new(*dx, z.to_vec())
                            .map_err(|e| input_err(format!("Profile: {e}")))?;
                        let loaded = LoadedInput {
                            name: "array".into(),
                            data: SurfaceData::Profile(MeasuredProfile {
                                profile,
                                x0: 0.0,
                                dropout_fraction: 0.0,
                                longest_gap: 0.0,
                                trimmed: None,
                            }),
                        };
                        call(&loaded)?;
                    }
                }
                PyResult::Ok(start.elapsed().as_secs_f64())
            })
            .collect::<PyResult<Vec<f64>>>()
    })?;
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// The default tyre parameters as JSON text (`tyre_contact.Tyre`), or those of `json` with
/// its fields replaced, validated.
#[pyfunction]
#[pyo3(signature = (json = None))]
fn tyre_json(json: Option<&str>) -> PyResult<String> {
    let tyre = tyre_of(json)?;
    serde_json::to_string(&tyre).map_err(|e| input_err(e.to_string()))
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("ReadError", py.get_type::<ReadError>())?;
    m.add_class::<Profile>()?;
    m.add_class::<Surface>()?;
    m.add_class::<EnvelopeRun>()?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(default_surface, m)?)?;
    m.add_function(wrap_pyfunction!(strip, m)?)?;
    m.add_function(wrap_pyfunction!(envelope, m)?)?;
    m.add_function(wrap_pyfunction!(pressure, m)?)?;
    m.add_function(wrap_pyfunction!(exact, m)?)?;
    m.add_function(wrap_pyfunction!(rolling, m)?)?;
    m.add_function(wrap_pyfunction!(texture, m)?)?;
    m.add_function(wrap_pyfunction!(tyre_json, m)?)?;
    m.add_function(wrap_pyfunction!(rust_envelope_seconds, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
