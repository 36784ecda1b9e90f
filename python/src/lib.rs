//! Python bindings of grainrig (PyO3 + numpy). The native module `grainrig._native` holds
//! the functions; the Python package `grainrig` (python/grainrig/__init__.py) re-exports
//! them with numpy-array conversion of the inputs and of long numeric lists in the results.
//!
//! Every function calls the same library code as the command line: the analysers of
//! `grainrig::signal`, the material fit and query of `grainrig::material`, and
//! `grainrig::scene::run`. Results are the library's typed, serde-serialisable results turned
//! into Python dicts (`pythonize`), with the keys of `grainrig ... --json`.
//! Library errors become `ValueError` with the library's message (file, line, field).

use grainrig::material::analysis::{fit_material, MasterOptions, ShiftChoice, TermChoice};
use grainrig::material::dmta::{DmtaData, DmtaPoint};
use grainrig::material::fit::PronyFitOptions;
use grainrig::material::model::MaterialModel;
use grainrig::material::tts::celsius_to_kelvin;
use grainrig::signal::energy::{self as energy_analyser, EnergyOptions};
use grainrig::signal::hysteresis::{self, DisplacementFrom, LoopInput, LoopOptions};
use grainrig::signal::power::{self as power_flow, PowerOptions};
use grainrig::signal::spectrum::Window;
use grainrig::signal::Trace;
use numpy::PyReadonlyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::{Path, PathBuf};

/// The library's error as a Python `ValueError` with its message.
fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A serialisable value as a Python object (dicts, lists, floats, ints, strings, bools).
fn to_py<T: serde::Serialize>(py: Python<'_>, v: &T) -> PyResult<Py<PyAny>> {
    Ok(pythonize::pythonize(py, v).map_err(err)?.unbind())
}

/// The name given to arrays passed from Python in error messages.
const ARRAYS: &str = "<arrays>";

/// A trace on `t` with the named channels, after the checks the CSV reader makes on a file:
/// equal lengths, finite times, strictly increasing and uniform within `time_tolerance`
/// (relative deviation of a step from the mean step).
fn trace(t: &[f64], channels: &[(&str, &[f64])], time_tolerance: f64) -> PyResult<Trace> {
    if t.len() < 2 {
        return Err(err(format!(
            "t has {} sample(s); at least two are needed for a sample rate",
            t.len()
        )));
    }
    if let Some(i) = t.iter().position(|v| !v.is_finite()) {
        return Err(err(format!("t[{i}] = {} is not finite", t[i])));
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if !(dt > 0.0) {
        return Err(err("t must increase"));
    }
    if let Some(i) = t
        .windows(2)
        .position(|w| ((w[1] - w[0]) - dt).abs() > time_tolerance * dt)
    {
        return Err(err(format!(
            "t is not uniform: step {i}→{} is {:e} s, the mean step {dt:e} s (tolerance {time_tolerance} relative)",
            i + 1,
            t[i + 1] - t[i]
        )));
    }
    let mut tr = Trace::new(t.to_vec());
    for (name, d) in channels {
        if d.len() != t.len() {
            return Err(err(format!(
                "{name} has {} samples but t has {}",
                d.len(),
                t.len()
            )));
        }
        tr.set_channel(*name, d.to_vec()).map_err(err)?;
    }
    Ok(tr)
}

/// Dissipated power by FFT power flow (thesis eq 3-25), C_eq (eq 3-35), X, Γ per tone —
/// the analyser of `grainrig analyse power`.
///
/// Parameters
/// ----------
/// t : array of float, s — uniform sample times.
/// force : array of float, N — force into the medium.
/// motion : array of float — acceleration (m/s²) by default; see ``motion_kind``.
/// motion_kind : "acceleration" | "velocity" | "displacement".
/// frequencies_hz : list of float, optional — the excitation tones (default: detected).
/// window : str — "hann" (default), "rect", "hamming", "blackman", "flattop", "kaiser:β", "tukey:α".
/// segments : int — segments for the 95 % uncertainty (default 8).
/// skip_start_s : float — start-up transient to skip, s.
/// welch : bool — also the Welch cross-spectrum estimate.
/// time_tolerance : float — allowed relative deviation of a time step (default 0.01).
///
/// Returns
/// -------
/// dict — ``power_w``, ``power_w_uncertainty``, ``ceq_n_s_per_m``, ``frequency_hz``,
/// ``displacement_amplitude_m``, ``gamma``, ``tones`` (one dict per tone), … (the keys of
/// ``grainrig analyse power --json``).
#[pyfunction]
#[pyo3(signature = (t, force, motion, *, motion_kind="acceleration", frequencies_hz=None,
    window="hann", segments=8, skip_start_s=0.0, welch=false, time_tolerance=0.01))]
#[allow(clippy::too_many_arguments)]
fn power(
    py: Python<'_>,
    t: PyReadonlyArray1<'_, f64>,
    force: PyReadonlyArray1<'_, f64>,
    motion: PyReadonlyArray1<'_, f64>,
    motion_kind: &str,
    frequencies_hz: Option<Vec<f64>>,
    window: &str,
    segments: usize,
    skip_start_s: f64,
    welch: bool,
    time_tolerance: f64,
) -> PyResult<Py<PyAny>> {
    let column = match motion_kind {
        "acceleration" | "accel" => "accel_m_s2",
        "velocity" | "vel" => "vel_m_s",
        "displacement" | "disp" => "disp_m",
        other => {
            return Err(err(format!(
                "motion_kind '{other}': use acceleration, velocity or displacement"
            )))
        }
    };
    let window: Window = window.parse().map_err(err)?;
    let tr = trace(
        t.as_slice()?,
        &[("force_n", force.as_slice()?), (column, motion.as_slice()?)],
        time_tolerance,
    )?;
    let o = PowerOptions {
        frequencies_hz: frequencies_hz.unwrap_or_default(),
        window,
        welch,
        segments,
        skip_start_s,
        verify_given_tones: true,
        ..Default::default()
    };
    let r = py
        .detach(|| power_flow::analyse_trace(&tr, Path::new(ARRAYS), &o))
        .map_err(err)?;
    to_py(py, &r)
}

/// Hysteresis loops: stiffness, loss factor and energy per cycle (thesis eq 5-18, 3-31,
/// 5-9) — the analyser of `grainrig analyse loop`.
///
/// Parameters
/// ----------
/// t : array of float, s — uniform sample times.
/// force : array of float, N — force-transducer reading.
/// disp : array of float, m, optional — displacement (else integrated from accel or vel).
/// accel : array of float, m/s², optional — needed with a moving mass.
/// vel : array of float, m/s, optional.
/// bias_stiffness_n_per_m, moving_mass_kg : float — rig constants of eq 5-18 (default 0).
/// particles : int — specimens loaded in parallel (default 1).
/// loss_offset : float — subtracted from every η (default 0).
/// frequency_hz : float, optional — excitation frequency (default: detected).
/// skip_cycles : int — cycles discarded at the start.
/// displacement_from : "disp" | "accel" | "vel" — the source of x (default: "disp").
/// integration_band_hz : (low, high), optional — band of the spectral integration.
///
/// Returns
/// -------
/// dict — ``frequency_hz``, ``cycles``, ``stiffness_n_per_m`` and ``loss_factor`` (each
/// min/mean/max/uncertainty), ``energy_per_cycle_j``, ``power_w``, ``per_cycle``, …
#[pyfunction]
#[pyo3(name = "loop", signature = (t, force, disp=None, *, accel=None, vel=None,
    bias_stiffness_n_per_m=0.0, moving_mass_kg=0.0, particles=1, loss_offset=0.0,
    frequency_hz=None, skip_cycles=0, displacement_from="disp", integration_band_hz=None,
    time_tolerance=0.01))]
#[allow(clippy::too_many_arguments)]
fn loop_(
    py: Python<'_>,
    t: PyReadonlyArray1<'_, f64>,
    force: PyReadonlyArray1<'_, f64>,
    disp: Option<PyReadonlyArray1<'_, f64>>,
    accel: Option<PyReadonlyArray1<'_, f64>>,
    vel: Option<PyReadonlyArray1<'_, f64>>,
    bias_stiffness_n_per_m: f64,
    moving_mass_kg: f64,
    particles: usize,
    loss_offset: f64,
    frequency_hz: Option<f64>,
    skip_cycles: usize,
    displacement_from: &str,
    integration_band_hz: Option<(f64, f64)>,
    time_tolerance: f64,
) -> PyResult<Py<PyAny>> {
    let mut ch: Vec<(&str, &[f64])> = vec![("force_n", force.as_slice()?)];
    for (name, a) in [("disp_m", &disp), ("accel_m_s2", &accel), ("vel_m_s", &vel)] {
        if let Some(a) = a {
            ch.push((name, a.as_slice()?));
        }
    }
    let tr = trace(t.as_slice()?, &ch, time_tolerance)?;
    let o = LoopOptions {
        bias_stiffness_n_per_m,
        moving_mass_kg,
        particles,
        loss_offset,
        frequency_hz,
        skip_cycles,
    };
    let input = LoopInput {
        displacement: displacement_from
            .parse::<DisplacementFrom>()
            .map_err(err)?,
        band_hz: integration_band_hz,
        verify_frequency: true,
    };
    let r = py
        .detach(|| hysteresis::analyse_trace_with(&tr, Path::new(ARRAYS), &o, &input))
        .map_err(err)?;
    to_py(py, &r.result)
}

/// Power as the slope of cumulative dissipated energy after the transient — the analyser
/// of `grainrig analyse energy`.
///
/// Parameters
/// ----------
/// t : array of float, s — uniform sample times.
/// columns : dict of str → array of float, J — cumulative energy per mechanism
///     (e.g. ``{"dissipated_friction_j": …}``).
/// total : array of float, J, optional — the total (default: the sum of the columns).
/// frequency_hz : float, optional — blocks become whole periods (recommended).
/// blocks : int — number of blocks (default 20, at least 4).
/// tolerance : float — relative tolerance on block slopes for steady state (default 0.05).
/// transient_end_s : float, optional — force the end of the transient.
///
/// Returns
/// -------
/// dict — ``transient_end_s``, ``fit_start_s``, ``fit_end_s``, ``blocks_used``, ``total``
/// and ``columns`` (each ``name``, ``power_w``, ``power_w_uncertainty``), ``notes``.
#[pyfunction]
#[pyo3(signature = (t, columns, total=None, *, frequency_hz=None, blocks=20, tolerance=0.05,
    transient_end_s=None, time_tolerance=0.01))]
#[allow(clippy::too_many_arguments)]
fn energy(
    py: Python<'_>,
    t: PyReadonlyArray1<'_, f64>,
    columns: Vec<(String, PyReadonlyArray1<'_, f64>)>,
    total: Option<PyReadonlyArray1<'_, f64>>,
    frequency_hz: Option<f64>,
    blocks: usize,
    tolerance: f64,
    transient_end_s: Option<f64>,
    time_tolerance: f64,
) -> PyResult<Py<PyAny>> {
    if blocks < 4 {
        return Err(err(format!("blocks = {blocks}: at least 4 are needed")));
    }
    let mut ch: Vec<(&str, &[f64])> = Vec::new();
    for (n, a) in &columns {
        ch.push((n.as_str(), a.as_slice()?));
    }
    let tot = match &total {
        Some(a) => Some(a.as_slice()?),
        None => None,
    };
    // The same checks as for a file, on every column.
    let mut all = ch.clone();
    if let Some(a) = tot {
        all.push(("total", a));
    }
    let tr = trace(t.as_slice()?, &all, time_tolerance)?;
    let fs = tr.checked_sample_rate(Path::new(ARRAYS)).map_err(err)?;
    if let Some(te) = transient_end_s {
        let dur = tr.time[tr.len() - 1] - tr.time[0];
        if !(te < dur) {
            return Err(err(format!(
                "transient_end_s {te} is not inside the record ({dur} s long)"
            )));
        }
    }
    let o = EnergyOptions {
        frequency_hz,
        blocks,
        tolerance,
        transient_end_s,
    };
    let r = py
        .detach(|| energy_analyser::analyse(fs, &ch, tot, &o))
        .map_err(err)?;
    to_py(py, &r)
}

/// DMTA data from a path (any layout the CLI reads) or a dict of arrays
/// (temperature_c, frequency_hz, storage_modulus_pa, tan_delta).
fn dmta(data: &Bound<'_, PyAny>) -> PyResult<DmtaData> {
    if let Ok(d) = data.cast::<PyDict>() {
        let col = |k: &str| -> PyResult<Vec<f64>> {
            d.get_item(k)?
                .ok_or_else(|| err(format!("data: missing key '{k}'")))?
                .extract::<Vec<f64>>()
        };
        let (tc, f, e, tan) = (
            col("temperature_c")?,
            col("frequency_hz")?,
            col("storage_modulus_pa")?,
            col("tan_delta")?,
        );
        let n = tc.len();
        if f.len() != n || e.len() != n || tan.len() != n {
            return Err(err("data: the four arrays must have the same length"));
        }
        let points = (0..n)
            .map(|i| DmtaPoint {
                temperature_k: celsius_to_kelvin(tc[i]),
                frequency_hz: f[i],
                storage_modulus_pa: e[i],
                tan_delta: tan[i],
                line: 0,
            })
            .collect();
        return DmtaData::from_points(points, Path::new(ARRAYS)).map_err(err);
    }
    let p: PathBuf = data.extract()?;
    Ok(DmtaData::read_with_report(&p).map_err(err)?.0)
}

/// Fit a Prony series to the master curve of DMTA data — `grainrig material fit`.
///
/// Parameters
/// ----------
/// data : str | os.PathLike | dict — a DMTA file (any layout ``material fit --data``
///     reads) or a dict of arrays ``temperature_c``, ``frequency_hz``,
///     ``storage_modulus_pa``, ``tan_delta``.
/// reference_c : float — reference temperature of the series, °C (default 20).
/// terms : int — number of Prony terms (default 20); ``auto=True`` picks the fewest
///     meeting ``target_log_storage`` and ``target_tan_delta`` (up to ``max_terms``).
/// shift : "fitted" | "fitted-wlf" | "given-wlf" — the shift law of the master curve.
/// c1, c2, t0_c : float — given WLF constants (default 8.99, 97.30 K, −30 °C).
/// tau_range_s : (min, max), optional — relaxation-time range.
///
/// Returns
/// -------
/// dict — ``model`` (pass it to :func:`query`, or save it as JSON for
/// ``material query --model``), ``fit`` (series, errors, terms), ``analysis`` (artefacts,
/// shifts, WLF fit, collapse quality), ``auto``.
#[pyfunction]
#[pyo3(signature = (data, *, reference_c=20.0, terms=20, auto=false, target_log_storage=0.04,
    target_tan_delta=0.07, max_terms=40, shift="fitted", c1=8.99, c2=97.30, t0_c=-30.0,
    tau_range_s=None))]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    reference_c: f64,
    terms: usize,
    auto: bool,
    target_log_storage: f64,
    target_tan_delta: f64,
    max_terms: usize,
    shift: &str,
    c1: f64,
    c2: f64,
    t0_c: f64,
    tau_range_s: Option<(f64, f64)>,
) -> PyResult<Py<PyAny>> {
    let d = dmta(data)?;
    let shift = match shift {
        "fitted" => ShiftChoice::Fitted,
        "fitted-wlf" => ShiftChoice::FittedWlf,
        "given-wlf" => ShiftChoice::GivenWlf,
        other => {
            return Err(err(format!(
                "shift '{other}': use fitted, fitted-wlf or given-wlf"
            )))
        }
    };
    let o = MasterOptions {
        reference_temperature_c: reference_c,
        given_wlf: grainrig::material::tts::Wlf::new(c1, c2, celsius_to_kelvin(t0_c))
            .map_err(err)?,
        wlf_fit_t0_c: t0_c,
        shift,
        ..MasterOptions::default()
    };
    let choice = if auto {
        TermChoice::Auto {
            target_log10_storage: target_log_storage,
            target_tan_delta,
            max_terms,
        }
    } else {
        TermChoice::Fixed(terms)
    };
    let fo = PronyFitOptions {
        tau_range_s,
        ..PronyFitOptions::default()
    };
    let f = py
        .detach(|| fit_material(&d, &o, choice, &fo))
        .map_err(err)?;
    to_py(py, &f)
}

/// A material model from a dict (``fit(...)["model"]``) or a saved model file.
fn model(m: &Bound<'_, PyAny>) -> PyResult<MaterialModel> {
    if m.is_instance_of::<PyDict>() {
        return pythonize::depythonize(m).map_err(|e| err(format!("model: {e}")));
    }
    let p: PathBuf = m.extract()?;
    MaterialModel::load(&p).map_err(err)
}

/// Storage modulus, loss factor and loss modulus at a temperature and frequency (the
/// nomogram) — `grainrig material query`.
///
/// Parameters
/// ----------
/// model : dict | str | os.PathLike — ``fit(...)["model"]`` or a model file saved by
///     ``grainrig material fit --out``.
/// temperature_c : float | array of float, °C.
/// frequency_hz : float | array of float, Hz (broadcast against ``temperature_c``).
///
/// Returns
/// -------
/// dict — ``storage_modulus_pa``, ``loss_modulus_pa``, ``loss_factor``,
/// ``reduced_frequency_hz``, ``log10_shift``, ``extrapolated``: floats for scalar input,
/// arrays for array input.
#[pyfunction]
fn query_points(
    py: Python<'_>,
    model_: &Bound<'_, PyAny>,
    temperature_c: Vec<f64>,
    frequency_hz: Vec<f64>,
) -> PyResult<Py<PyAny>> {
    let m = model(model_)?;
    if temperature_c.len() != frequency_hz.len() {
        return Err(err("temperature_c and frequency_hz must have the same length"));
    }
    let pts = temperature_c
        .iter()
        .zip(&frequency_hz)
        .map(|(&t, &f)| m.query(celsius_to_kelvin(t), f))
        .collect::<grainrig::Result<Vec<_>>>()
        .map_err(err)?;
    to_py(py, &pts)
}

/// Run a scene (a `rigs/*.toml` file or a dict of its keys) — `grainrig run`.
///
/// Parameters
/// ----------
/// scene : str | os.PathLike | dict — the scene file, or its content as a dict (paths in it
///     are relative to ``base_dir``, default the working directory).
/// set : dict, optional — overrides ``{"shaking.frequency_hz": 90}`` as ``--set`` does.
/// out_dir, plot_dir : str, optional — where traces and figures go (default: nowhere, or the
///     scene's own output directory).
/// halve_dt : bool — also run at half the time step (error estimate).
/// base_dir : str, optional — the directory a dict scene's paths are relative to.
///
/// Returns
/// -------
/// dict — the typed result with its ``kind``: exactly the object ``grainrig run --json``
/// prints (the container kind: ``points`` with ``power_w``, ``power_w_uncertainty``, …).
#[pyfunction]
#[pyo3(signature = (scene, *, set=None, out_dir=None, plot_dir=None, halve_dt=false,
    base_dir=None))]
fn run(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    set: Option<Vec<(String, Bound<'_, PyAny>)>>,
    out_dir: Option<PathBuf>,
    plot_dir: Option<PathBuf>,
    halve_dt: bool,
    base_dir: Option<PathBuf>,
) -> PyResult<Py<PyAny>> {
    use grainrig::scene::{RunOptions, SceneDoc};
    let mut doc = if scene.is_instance_of::<PyDict>() {
        let v: toml::Value = pythonize::depythonize(scene).map_err(|e| err(format!("scene: {e}")))?;
        let text = toml::to_string(&v).map_err(|e| err(format!("scene: {e}")))?;
        let base = match base_dir {
            Some(b) => b,
            None => std::env::current_dir().map_err(err)?,
        };
        SceneDoc::from_text(&base.join("scene.toml"), &text).map_err(err)?
    } else {
        let p: PathBuf = scene.extract()?;
        SceneDoc::read(&p).map_err(err)?
    };
    for (k, v) in set.unwrap_or_default() {
        // A Python value as the TOML text of --set (strings quoted, numbers as written).
        let text = if v.is_instance_of::<PyString>() {
            toml::Value::String(v.extract()?).to_string()
        } else {
            let tv: toml::Value = pythonize::depythonize(&v).map_err(|e| err(format!("set {k}: {e}")))?;
            tv.to_string()
        };
        doc.set(&k, &text).map_err(err)?;
    }
    let opts = RunOptions {
        plot_dir,
        svg: false,
        out_dir,
        halve_dt,
        progress: false,
    };
    let outcome = py
        .detach(|| grainrig::scene::run(&doc, &opts))
        .map_err(err)?;
    // The object `grainrig run --json` prints, with the scene's kind.
    let mut json = outcome.report.to_json();
    if let (Some(m), Some(kind)) = (json.as_object_mut(), outcome.result.to_json().get("kind")) {
        m.entry("kind").or_insert_with(|| kind.clone());
    }
    to_py(py, &json)
}

/// The native part of the `grainrig` Python package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(power, m)?)?;
    m.add_function(wrap_pyfunction!(loop_, m)?)?;
    m.add_function(wrap_pyfunction!(energy, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(query_points, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
