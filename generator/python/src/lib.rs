//! The Python module `derailment`: the generator's record readers, intensity measures,
//! response spectra and running SI, the baked fragility table (firmware_core's `Table` and
//! `Fragility`) and firmware_core's streaming evaluator ([`evaluator`]).
//!
//! Inputs are numpy arrays (1-D float64; other dtypes are refused with a `TypeError` naming
//! the dtype, NaN, infinities, empty arrays and dt <= 0 with a `ValueError`) or obspy `Trace`
//! objects (recognised by their `data` and `stats.delta` attributes, no import of obspy).
//! Every computation on samples runs with the GIL released; the samples are copied once
//! (8 bytes per sample, well under 1 % of a spectrum's cost) before the GIL is released, so
//! that another Python thread writing into the array cannot race with the computation.
//! Errors of the Rust side become Python exceptions carrying its message (file and line for a
//! record, the refused field for a table).

use std::path::PathBuf;

use firmware_core::{Fragility, Table};
use generator::bridge::{self, Sdof};
use generator::records::{self, Record, RecordError, RecordMeta};
use generator::spectra::{self, Ims, SiGrid};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

mod evaluator;

/// Names of the 8 deck IMs, in the order of [`Ims::NAMES`] (as `generator ims` prints them).
const DECK_NAMES: [&str; 8] = [
    "pda", "pdv", "pdd", "psa_d", "psv_d", "psd_d", "si_d", "asi_d",
];

/// A `ValueError` with `msg`.
fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A record reader's error: `OSError` when the file cannot be read, `ValueError` otherwise;
/// the message is the reader's (file and line).
fn record_error(e: RecordError) -> PyErr {
    match e {
        RecordError::Io { .. } => PyOSError::new_err(e.to_string()),
        other => value_error(other.to_string()),
    }
}

/// Acceleration samples (m/s²) and the time step of a signal handed in from Python.
struct Signal {
    acc: Vec<f64>,
    dt: f64,
}

/// Copies a 1-D float64 array (any strides) into a `Vec`; `TypeError` for anything else.
fn f64_vec(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        let r = a.readonly();
        return Ok(match r.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => r.as_array().iter().copied().collect(),
        });
    }
    Err(match obj.cast::<PyUntypedArray>() {
        Ok(u) => PyTypeError::new_err(format!(
            "{what} must be a 1-D float64 numpy array, got a {}-D array of dtype {}; \
             convert it with numpy.ascontiguousarray(x, dtype=numpy.float64)",
            u.ndim(),
            u.dtype()
        )),
        Err(_) => PyTypeError::new_err(format!(
            "{what} must be a 1-D float64 numpy array (or an obspy Trace), got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "an unknown type".into())
        )),
    })
}

/// Refuses an empty sequence and any non-finite value (naming the first one).
fn check_finite(x: &[f64], what: &str) -> PyResult<()> {
    if x.is_empty() {
        return Err(value_error(format!("{what} is empty")));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(value_error(format!(
            "{what}[{i}] = {} is not finite (NaN or infinite)",
            x[i]
        )));
    }
    Ok(())
}

/// Checks a time step: positive, finite, at most the readers' bound.
fn check_dt(dt: f64) -> PyResult<f64> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(value_error(format!(
            "dt = {dt} s must be positive and finite"
        )));
    }
    if dt > records::MAX_DT_S {
        return Err(value_error(format!(
            "dt = {dt} s is longer than {} s: no strong-motion record is sampled that coarsely",
            records::MAX_DT_S
        )));
    }
    Ok(dt)
}

/// The acceleration of `acc` (a float64 array, or an obspy `Trace` whose float data are
/// taken as m/s² and whose `stats.delta` is the time step) and its time step.
fn signal(acc: &Bound<'_, PyAny>, dt: Option<f64>) -> PyResult<Signal> {
    let is_trace = acc.hasattr("stats")? && acc.hasattr("data")?;
    let (samples, dt) = if is_trace {
        let delta: f64 = acc
            .getattr("stats")?
            .getattr("delta")?
            .extract()
            .map_err(|_| PyTypeError::new_err("trace.stats.delta must be a number"))?;
        if let Some(d) = dt {
            if (d - delta).abs() > 1e-12 * delta.abs() {
                return Err(value_error(format!(
                    "dt = {d} s differs from the trace's stats.delta = {delta} s; pass one"
                )));
            }
        }
        let data = acc.getattr("data")?;
        // float32 traces are widened; integer data are counts, not m/s²
        let kind: String = data
            .getattr("dtype")
            .and_then(|d| d.getattr("kind"))
            .and_then(|k| k.extract())
            .unwrap_or_default();
        if kind != "f" {
            return Err(PyTypeError::new_err(format!(
                "trace.data must hold floating-point acceleration in m/s2, got dtype kind `{kind}` \
                 (raw counts? convert them first, e.g. trace.remove_response(output='ACC'))"
            )));
        }
        let data = data.call_method1("astype", ("float64",))?;
        (f64_vec(&data, "trace.data")?, delta)
    } else {
        let dt = dt.ok_or_else(|| PyTypeError::new_err("dt (s) is required with an array"))?;
        (f64_vec(acc, "acc")?, dt)
    };
    check_finite(&samples, "acc")?;
    Ok(Signal {
        acc: samples,
        dt: check_dt(dt)?,
    })
}

/// Checks a damping ratio in [0, 1).
fn check_damping(name: &'static str, zeta: f64) -> PyResult<f64> {
    generator::cli::config::damping(name, zeta).map_err(|e| value_error(e.to_string()))
}

/// The metadata of a record as a dict.
fn meta_dict<'py>(py: Python<'py>, name: &str, m: &RecordMeta) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", name)?;
    d.set_item(
        "source",
        m.source.as_ref().map(|p| p.to_string_lossy().into_owned()),
    )?;
    d.set_item("format", format!("{:?}", m.format))?;
    d.set_item("unit", m.unit.map(|u| u.to_string()))?;
    d.set_item("component", m.component.clone())?;
    d.set_item("event", m.event.clone())?;
    d.set_item("station", m.station.clone())?;
    d.set_item("magnitude", m.magnitude)?;
    d.set_item("number", m.number.clone())?;
    d.set_item("notes", m.notes.clone())?;
    Ok(d)
}

/// (acc, dt, meta) of one record.
fn record_tuple<'py>(
    py: Python<'py>,
    r: Record,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, Bound<'py, PyDict>)> {
    let meta = meta_dict(py, &r.name, &r.meta)?;
    Ok((PyArray1::from_vec(py, r.acc), r.dt, meta))
}

/// Reads one ground-motion record, the format detected from the content (PEER NGA `.AT2`
/// West1/West2, the FEMA two-column text in g, `ELCENTRO.DAT`, K-NET/KiK-net ASCII, JMA CSV:
/// the first component).
///
/// Returns `(acc, dt, meta)`: acceleration in m/s² (first sample at t = 0), time step in s,
/// and a dict of the record's description (name, source, format, unit, component, event,
/// station, magnitude, number, notes). Raises `OSError` if the file cannot be read and
/// `ValueError` naming the file and line for a malformed one.
#[pyfunction]
fn read_record<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, Bound<'py, PyDict>)> {
    let r = py
        .detach(|| records::read_record(&path))
        .map_err(record_error)?;
    record_tuple(py, r)
}

/// Every component a record file holds (three for the JMA CSV, one otherwise), as a list of
/// `(acc, dt, meta)` tuples.
#[pyfunction]
fn read_components<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyList>> {
    let all = py
        .detach(|| records::read_components(&path))
        .map_err(record_error)?;
    let out = PyList::empty(py);
    for r in all {
        out.append(record_tuple(py, r)?)?;
    }
    Ok(out)
}

/// Puts the 8 values of `ims` into `d` under `names`.
fn put_ims(d: &Bound<'_, PyDict>, names: &[&str; 8], ims: &Ims) -> PyResult<()> {
    for (k, v) in names.iter().zip(ims.values()) {
        d.set_item(*k, v)?;
    }
    Ok(())
}

/// The intensity measures of a ground motion (SI units), as `generator ims` computes them.
///
/// Ground: pga (m/s²), pgv (m/s), pgd (m) (cumulative trapezoids from rest, no baseline
/// correction), psa, psv, psd (peaks over T = 0.05..5.00 s, step 0.01 s), si = ∫ PSV dT and
/// asi = ∫ PSA dT over T = 0.10..2.50 s (trapezoid, 241 periods, no 1/2.4 factor; m, m/s), at
/// damping ratio `damping`. With `bridge_freq` (Hz) also the 8 IMs of the absolute deck
/// motion of the bridge SDOF (damping `bridge_damping`): pda, pdv, pdd, psa_d, psv_d, psd_d,
/// si_d, asi_d, the paper's 16 IMs. With `pga` (m/s²) the record is first scaled to that PGA;
/// the factor is returned under `scale`.
#[pyfunction]
#[pyo3(signature = (acc, dt=None, pga=None, bridge_freq=None, damping=0.05, bridge_damping=0.05))]
fn ims<'py>(
    py: Python<'py>,
    acc: &Bound<'py, PyAny>,
    dt: Option<f64>,
    pga: Option<f64>,
    bridge_freq: Option<f64>,
    damping: f64,
    bridge_damping: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let s = signal(acc, dt)?;
    let zeta = check_damping("damping", damping)?;
    let pga = pga
        .map(|p| generator::cli::config::pga("pga", p).map_err(|e| value_error(e.to_string())))
        .transpose()?;
    let sdof = match bridge_freq {
        Some(f) => {
            let f = generator::cli::config::bridge_freq("bridge_freq", f)
                .map_err(|e| value_error(e.to_string()))?;
            Some(Sdof::from_frequency(
                f,
                check_damping("bridge_damping", bridge_damping)?,
            ))
        }
        None => None,
    };
    let (ground, deck, scale) = py.detach(move || {
        let mut acc = s.acc;
        let peak = spectra::peak_abs(&acc);
        let scale = match pga {
            Some(p) if peak > 0.0 => p / peak,
            _ => 1.0,
        };
        if scale != 1.0 {
            acc.iter_mut().for_each(|a| *a *= scale);
        }
        let ground = spectra::ims_with_zeta(&acc, s.dt, zeta);
        let deck = sdof.map(|b| {
            let d = bridge::deck_motion(&b, &acc, s.dt);
            // the deck's spectral IMs at `damping` (generator's ims_deck fixes 5 %), its
            // peaks from the absolute deck motion
            let mut im = spectra::ims_with_zeta(&d.lateral_acc, s.dt, zeta);
            im.pgv = spectra::peak_abs(&d.lateral_vel);
            im.pgd = spectra::peak_abs(&d.lateral);
            im
        });
        (ground, deck, scale)
    });
    let d = PyDict::new(py);
    put_ims(&d, &Ims::NAMES, &ground)?;
    if let Some(deck) = deck {
        put_ims(&d, &DECK_NAMES, &deck)?;
    }
    d.set_item("scale", scale)?;
    Ok(d)
}

/// Periods (s) from an optional float64 array: finite, positive, non-empty.
fn periods_of(periods: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    let t = match periods {
        Some(p) => f64_vec(p, "periods")?,
        None => spectra::peak_periods(),
    };
    check_finite(&t, "periods")?;
    if let Some(i) = t.iter().position(|&v| v <= 0.0) {
        return Err(value_error(format!(
            "periods[{i}] = {} s must be positive",
            t[i]
        )));
    }
    Ok(t)
}

/// Response spectra of `acc` (m/s², step `dt` s) by the exact Nigam-Jennings recursion (the
/// acceleration linear between samples, oscillators at rest at t = 0, peaks over the samples).
///
/// Returns `(sd, psv, psa)`: Sd = max |x| (m), PSV = ω Sd (m/s), PSA = ω² Sd (m/s²) at each
/// period (s; default the 496 periods 0.05..5.00 s), damping ratio `damping`.
#[pyfunction]
#[pyo3(signature = (acc, dt=None, periods=None, damping=0.05))]
#[allow(clippy::type_complexity)]
fn spectrum<'py>(
    py: Python<'py>,
    acc: &Bound<'py, PyAny>,
    dt: Option<f64>,
    periods: Option<&Bound<'py, PyAny>>,
    damping: f64,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let s = signal(acc, dt)?;
    let t = periods_of(periods)?;
    let zeta = check_damping("damping", damping)?;
    let (sd, psv, psa) = py.detach(move || {
        let sd = spectra::sd_spectrum(&s.acc, s.dt, &t, zeta);
        let w: Vec<f64> = t.iter().map(|t| 2.0 * std::f64::consts::PI / t).collect();
        let psv: Vec<f64> = w.iter().zip(&sd).map(|(w, d)| w * d).collect();
        let psa: Vec<f64> = w.iter().zip(&sd).map(|(w, d)| w * w * d).collect();
        (sd, psv, psa)
    });
    Ok((
        PyArray1::from_vec(py, sd),
        PyArray1::from_vec(py, psv),
        PyArray1::from_vec(py, psa),
    ))
}

/// Running spectrum intensity SI_k (m) after each sample k of `acc` (m/s², step `dt` s): the
/// SI definition of `ims` (5 % by default, PSV, 0.10..2.50 s, trapezoid) with each Sd the
/// peak so far (`generator::spectra::running_si`). Non-decreasing; the last value is the
/// record's SI, `ims(acc, dt, damping=damping)["si"]` bit for bit. The f64 counterpart of the
/// evaluator's fixed-point running SI.
#[pyfunction]
#[pyo3(signature = (acc, dt=None, damping=0.05))]
fn running_si<'py>(
    py: Python<'py>,
    acc: &Bound<'py, PyAny>,
    dt: Option<f64>,
    damping: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let s = signal(acc, dt)?;
    let zeta = check_damping("damping", damping)?;
    let out = py.detach(move || spectra::running_si(&s.acc, s.dt, &SiGrid::housner(), zeta, 0));
    Ok(PyArray1::from_vec(py, out))
}

/// The 241 SI periods, T = 0.10..2.50 s step 0.01 s (exact hundredths).
#[pyfunction]
fn si_periods(py: Python<'_>) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_vec(py, spectra::si_periods())
}

/// The 496 peak-spectrum periods, T = 0.05..5.00 s step 0.01 s (exact hundredths).
#[pyfunction]
fn peak_periods(py: Python<'_>) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_vec(py, spectra::peak_periods())
}

/// A baked derailment fragility table (`.drft`, decoded and checked by firmware_core): the
/// lognormal α (median critical deck SI, m) and β per bridge frequency, linear interpolation of
/// ln α and β between the table's frequencies.
#[pyclass(module = "derailment", frozen)]
pub(crate) struct FragilityTable {
    pub(crate) inner: Table,
}

impl FragilityTable {
    fn fragility(&self, f_hz: f64) -> PyResult<Fragility> {
        Fragility::at(&self.inner, f_hz).map_err(|e| {
            let (lo, hi) = self.range();
            value_error(format!(
                "bridge frequency {f_hz} Hz: {e} (the table covers {lo}..{hi} Hz)"
            ))
        })
    }

    fn range(&self) -> (f32, f32) {
        let e = &self.inner.entries;
        (
            e.first().map_or(f32::NAN, |x| x.f_hz),
            e.last().map_or(f32::NAN, |x| x.f_hz),
        )
    }
}

#[pymethods]
impl FragilityTable {
    /// Reads and decodes a table file (CRC, SI definition and physical bounds checked).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<FragilityTable> {
        let bytes = std::fs::read(&path)
            .map_err(|e| PyOSError::new_err(format!("{}: cannot read: {e}", path.display())))?;
        let inner = Table::decode(&bytes).map_err(|e| {
            value_error(format!(
                "{}: table refused by firmware_core: {e}",
                path.display()
            ))
        })?;
        Ok(FragilityTable { inner })
    }

    /// Decodes a table from its bytes.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<FragilityTable> {
        let inner = Table::decode(data)
            .map_err(|e| value_error(format!("table refused by firmware_core: {e}")))?;
        Ok(FragilityTable { inner })
    }

    /// (α in m, β) at bridge frequency `f_hz` (Hz, inside the table's range).
    fn alpha_beta(&self, f_hz: f64) -> PyResult<(f64, f64)> {
        let fr = self.fragility(f_hz)?;
        Ok((fr.ln_alpha.exp(), fr.beta))
    }

    /// Derailment probability p_f = Φ((ln SI − ln α)/β) at deck SI `si` (m, >= 0; a float or a
    /// float64 array) on a bridge of frequency `f_hz`; p_f = 0 at SI = 0.
    fn pf<'py>(
        &self,
        py: Python<'py>,
        si: &Bound<'py, PyAny>,
        f_hz: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let fr = self.fragility(f_hz)?;
        let check = |v: f64, what: &str| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(value_error(format!(
                    "{what} = {v} m must be finite and >= 0"
                )))
            }
        };
        // a float (or numpy scalar) gives a float; any array, even of one element, an array
        if si.cast::<PyUntypedArray>().is_err() {
            if let Ok(x) = si.extract::<f64>() {
                return Ok(fr
                    .probability(check(x, "si")?)
                    .into_pyobject(py)?
                    .into_any());
            }
        }
        let x = f64_vec(si, "si")?;
        let p = x
            .iter()
            .enumerate()
            .map(|(i, &v)| check(v, &format!("si[{i}]")).map(|v| fr.probability(v)))
            .collect::<PyResult<Vec<f64>>>()?;
        Ok(PyArray1::from_vec(py, p).into_any())
    }

    /// The table's bridge frequencies (Hz).
    #[getter]
    fn frequencies(&self) -> Vec<f64> {
        self.inner
            .entries
            .iter()
            .map(|e| f64::from(e.f_hz))
            .collect()
    }

    /// The entries as dicts: f_hz, alpha_m, beta, n_records, n_censored, mean_si_l_m.
    #[getter]
    fn entries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for e in &self.inner.entries {
            let d = PyDict::new(py);
            d.set_item("f_hz", f64::from(e.f_hz))?;
            d.set_item("alpha_m", f64::from(e.ln_alpha).exp())?;
            d.set_item("beta", f64::from(e.beta))?;
            d.set_item("n_records", e.n_records)?;
            d.set_item("n_censored", e.n_censored)?;
            d.set_item("mean_si_l_m", f64::from(e.mean_si_l_m))?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Vehicle parameter set name.
    #[getter]
    fn vehicle(&self) -> &str {
        self.inner.vehicle.as_str()
    }

    /// Track parameter set name.
    #[getter]
    fn track(&self) -> &str {
        self.inner.track.as_str()
    }

    /// Train speed (km/h).
    #[getter]
    fn speed_kmh(&self) -> f64 {
        f64::from(self.inner.speed_kmh)
    }

    /// Derailment criterion: wheel lift (m).
    #[getter]
    fn wheel_lift_m(&self) -> f64 {
        f64::from(self.inner.wheel_lift_m)
    }

    fn __repr__(&self) -> String {
        let (lo, hi) = self.range();
        format!(
            "FragilityTable(vehicle={:?}, track={:?}, {} km/h, {} entries, {lo}..{hi} Hz)",
            self.inner.vehicle.as_str(),
            self.inner.track.as_str(),
            self.inner.speed_kmh,
            self.inner.entries.len()
        )
    }
}

/// Intensity measures, response spectra and running SI of ground motions, the derailment
/// fragility table and the device's streaming evaluator.
#[pymodule]
fn derailment(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_record, m)?)?;
    m.add_function(wrap_pyfunction!(read_components, m)?)?;
    m.add_function(wrap_pyfunction!(ims, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(running_si, m)?)?;
    m.add_function(wrap_pyfunction!(si_periods, m)?)?;
    m.add_function(wrap_pyfunction!(peak_periods, m)?)?;
    m.add_class::<FragilityTable>()?;
    evaluator::register(m)?;
    m.add("G", generator::units::G)?;
    Ok(())
}
