//! firmware_core's streaming evaluator from Python: `Config`, `Evaluator`, `decode`.
//!
//! A thin layer over `firmware_core::Evaluator` as `generator device replay` drives it: every
//! sample pushed, the message queue drained after each one, every message COBS-framed into
//! the byte stream a device sends; the messages handed back are those frames decoded again
//! (what a gateway sees), as the dicts of `generator device decode`.

use firmware_core::alarm::{DetectorConfig, Levels};
use firmware_core::evaluator::{
    DEFAULT_BRIDGE_DAMPING, DEFAULT_FULL_SCALE_COUNTS, DEFAULT_LSB_MPS2, DEFAULT_RATE_HZ,
};
use firmware_core::message::{self, MAX_FRAME};
use firmware_core::{BridgeSpec, Config as CoreConfig, Evaluator as Core, Mode, DEFAULT_PERIODS};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use serde_json::Value;

use crate::FragilityTable;

/// Evaluator configuration in physical units; the defaults are those of `generator device replay`.
#[pyclass(module = "derailment", frozen, get_all)]
#[derive(Clone)]
pub(crate) struct Config {
    /// Bridge frequency (Hz): selects α, β and, in ground mode, the bridge filter.
    bridge_freq: f64,
    /// `"deck"` (the sensor sees the deck) or `"ground"` (the evaluator filters the ground
    /// motion through its bridge SDOF).
    mode: String,
    /// Bridge damping ratio (ground-mode filter).
    bridge_damping: f64,
    /// Sample rate (Hz).
    rate_hz: f64,
    /// m/s² per count.
    lsb_mps2: f64,
    /// Full scale (counts); samples are clamped to it.
    full_scale_counts: i32,
    /// Saturation level (counts); |count| >= it is clipping.
    saturation_counts: i32,
    /// p_f of the caution level.
    caution_pf: f64,
    /// p_f of the stop level.
    stop_pf: f64,
    /// Event trigger (m/s²).
    trigger_mps2: f64,
    /// Quiet time that ends an event (s).
    quiet_s: f64,
    /// Unchanged-count time that flags a stuck sensor (s).
    stuck_s: f64,
    /// Running-mean offset that flags a fault (m/s²).
    offset_limit_mps2: f64,
    /// Time constant of the running mean (s).
    offset_tau_s: f64,
    /// Fault-free time after an event before faults are released (s).
    fault_hold_s: f64,
}

#[pymethods]
impl Config {
    #[new]
    #[pyo3(signature = (bridge_freq, mode="deck", bridge_damping=DEFAULT_BRIDGE_DAMPING,
        rate_hz=DEFAULT_RATE_HZ, lsb_mps2=DEFAULT_LSB_MPS2,
        full_scale_counts=DEFAULT_FULL_SCALE_COUNTS, saturation_counts=None,
        caution_pf=Levels::default().caution_pf, stop_pf=Levels::default().stop_pf,
        trigger_mps2=DetectorConfig::default().trigger_mps2,
        quiet_s=DetectorConfig::default().quiet_s, stuck_s=DetectorConfig::default().stuck_s,
        offset_limit_mps2=DetectorConfig::default().offset_limit_mps2,
        offset_tau_s=DetectorConfig::default().offset_tau_s, fault_hold_s=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        bridge_freq: f64,
        mode: &str,
        bridge_damping: f64,
        rate_hz: f64,
        lsb_mps2: f64,
        full_scale_counts: i32,
        saturation_counts: Option<i32>,
        caution_pf: f64,
        stop_pf: f64,
        trigger_mps2: f64,
        quiet_s: f64,
        stuck_s: f64,
        offset_limit_mps2: f64,
        offset_tau_s: f64,
        fault_hold_s: Option<f64>,
    ) -> PyResult<Config> {
        if mode != "deck" && mode != "ground" {
            return Err(PyValueError::new_err(format!(
                "mode = {mode:?} must be \"deck\" or \"ground\""
            )));
        }
        Ok(Config {
            bridge_freq,
            mode: mode.to_string(),
            bridge_damping,
            rate_hz,
            lsb_mps2,
            full_scale_counts,
            saturation_counts: saturation_counts.unwrap_or(full_scale_counts),
            caution_pf,
            stop_pf,
            trigger_mps2,
            quiet_s,
            stuck_s,
            offset_limit_mps2,
            offset_tau_s,
            fault_hold_s: fault_hold_s.unwrap_or(quiet_s),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Config(bridge_freq={}, mode={:?}, rate_hz={}, lsb_mps2={}, full_scale_counts={})",
            self.bridge_freq, self.mode, self.rate_hz, self.lsb_mps2, self.full_scale_counts
        )
    }
}

impl Config {
    fn core(&self) -> CoreConfig<1> {
        let mode = if self.mode == "ground" {
            Mode::Ground
        } else {
            Mode::Deck
        };
        let bridge = BridgeSpec {
            freq_hz: self.bridge_freq,
            damping: self.bridge_damping,
        };
        let mut c = CoreConfig::new(
            mode,
            self.rate_hz,
            self.lsb_mps2,
            self.full_scale_counts,
            [bridge],
        );
        c.saturation_counts = self.saturation_counts;
        c.levels = Levels {
            caution_pf: self.caution_pf,
            stop_pf: self.stop_pf,
        };
        c.detector = DetectorConfig {
            trigger_mps2: self.trigger_mps2,
            quiet_s: self.quiet_s,
            stuck_s: self.stuck_s,
            offset_limit_mps2: self.offset_limit_mps2,
            offset_tau_s: self.offset_tau_s,
            fault_hold_s: self.fault_hold_s,
        };
        c
    }
}

/// A JSON value as a Python object (dicts, lists, ints, floats, strings, None).
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(to_py(py, x)?)?;
            }
            l.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// The decoded items of a frame stream as dicts (`t_s` added when `rate_hz` is given).
fn decoded<'py>(
    py: Python<'py>,
    frames: &[u8],
    rate_hz: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    let (items, _) = generator::products::decode::decode_frames(frames);
    let out = PyList::empty(py);
    for f in &items {
        out.append(to_py(
            py,
            &generator::products::decode::frame_json(f, rate_hz),
        )?)?;
    }
    Ok(out)
}

/// Decodes a device's frame stream (COBS frames of postcard messages, each closed by a zero
/// byte) into a list of dicts, one per frame, as `generator device decode` prints them: `type`
/// (`event_start`, `alarm`, `fault`, `status`, `event_end`, `fault_cleared`) and its fields,
/// `t_s` when `rate_hz` is given; a frame that does not decode is an item of type `error`
/// with the byte offset of its delimiter, and decoding goes on. Bytes after the last zero (an
/// unfinished frame) are ignored.
#[pyfunction]
#[pyo3(signature = (frames, rate_hz=None))]
fn decode<'py>(
    py: Python<'py>,
    frames: &[u8],
    rate_hz: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    decoded(py, frames, rate_hz)
}

/// firmware_core's streaming evaluator (33 fixed-point oscillators, one bridge channel) with a
/// fragility table and a configuration.
#[pyclass(module = "derailment")]
pub(crate) struct Evaluator {
    core: Core<DEFAULT_PERIODS, 1>,
    rate_hz: f64,
    frames: Vec<u8>,
    last: Option<firmware_core::Output>,
}

#[pymethods]
impl Evaluator {
    /// `config` is a `Config` or a dict of its keyword arguments. Raises `ValueError` with
    /// firmware_core's reason when it refuses the configuration (a frequency outside the
    /// table, a rate outside 50..1000 Hz, ...).
    #[new]
    fn new(table: &Bound<'_, FragilityTable>, config: &Bound<'_, PyAny>) -> PyResult<Evaluator> {
        let cfg: Config = if let Ok(c) = config.cast::<Config>() {
            c.get().clone()
        } else if let Ok(d) = config.cast::<PyDict>() {
            let cls = config.py().get_type::<Config>();
            cls.call((), Some(d))?.cast::<Config>()?.get().clone()
        } else {
            return Err(PyTypeError::new_err(
                "config must be a derailment.Config or a dict",
            ));
        };
        let core = Core::new(&cfg.core(), &table.get().inner).map_err(|e| {
            PyValueError::new_err(format!(
                "evaluator configuration refused by firmware_core: {e}"
            ))
        })?;
        Ok(Evaluator {
            core,
            rate_hz: cfg.rate_hz,
            frames: Vec::new(),
            last: None,
        })
    }

    /// Pushes sensor counts (a 1-D int32 numpy array) one by one, draining the message queue
    /// after each as a device does; returns the messages sent during this call, decoded back
    /// from their frames (dicts as `decode` returns them, with `t_s`). The frames themselves
    /// accumulate until `take_frames`.
    fn push<'py>(
        &mut self,
        py: Python<'py>,
        counts: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyList>> {
        let counts: Vec<i32> = match counts.cast::<PyArray1<i32>>() {
            Ok(a) => {
                let r = a.readonly();
                match r.as_slice() {
                    Ok(s) => s.to_vec(),
                    Err(_) => r.as_array().iter().copied().collect(),
                }
            }
            Err(_) => {
                return Err(PyTypeError::new_err(
                    match counts.cast::<PyUntypedArray>() {
                        Ok(u) => format!(
                        "counts must be a 1-D int32 numpy array, got a {}-D array of dtype {}; \
                         convert it with numpy.asarray(x, dtype=numpy.int32)",
                        u.ndim(),
                        u.dtype()
                    ),
                        Err(_) => "counts must be a 1-D int32 numpy array".to_string(),
                    },
                ))
            }
        };
        let start = self.frames.len();
        let core = &mut self.core;
        let frames = &mut self.frames;
        let last = py.detach(|| -> Result<Option<firmware_core::Output>, String> {
            let mut buf = [0u8; MAX_FRAME];
            let mut last = None;
            for &c in &counts {
                last = Some(core.push(c));
                while let Some(m) = core.next_message() {
                    let k = message::encode(&m, &mut buf).map_err(|e| e.to_string())?;
                    frames.extend_from_slice(buf.get(..k).unwrap_or(&[]));
                }
            }
            Ok(last)
        });
        let last =
            last.map_err(|e| PyValueError::new_err(format!("message does not fit a frame: {e}")))?;
        if last.is_some() {
            self.last = last;
        }
        decoded(py, &self.frames[start..], Some(self.rate_hz))
    }

    /// The frame bytes sent since the last call (what the device wrote to its link).
    fn take_frames<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let b = PyBytes::new(py, &self.frames);
        self.frames.clear();
        b
    }

    /// Running SI (m) of the bridge channel.
    #[getter]
    fn si_m(&self) -> f64 {
        self.core.si_m(0).unwrap_or(f64::NAN)
    }

    /// p_f at the running SI.
    #[getter]
    fn p_f(&self) -> f64 {
        self.core.probability(0).unwrap_or(f64::NAN)
    }

    /// Index of the next sample.
    #[getter]
    fn sample_index(&self) -> u64 {
        self.core.sample_index()
    }

    /// Messages the queue dropped (none when drained after every sample, as `push` does).
    #[getter]
    fn dropped_messages(&self) -> u32 {
        self.core.dropped_messages()
    }

    /// SI thresholds (m) of the caution and stop levels.
    #[getter]
    fn thresholds_m(&self) -> (f64, f64) {
        let t = self.core.thresholds_m(0).unwrap_or([f64::NAN; 2]);
        (t[0], t[1])
    }

    /// (α in m, β) of the bridge frequency, as the evaluator interpolated them.
    #[getter]
    fn alpha_beta(&self) -> (f64, f64) {
        self.core
            .fragility(0)
            .map_or((f64::NAN, f64::NAN), |f| (f.ln_alpha.exp(), f.beta))
    }

    /// The unit's state after the last sample: `level`, `faults`, `in_event`, `safe` (safe
    /// only with no level latched and no fault; `None` before any sample).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(o) = self.last else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("level", generator::products::decode::level_name(o.level))?;
        d.set_item("faults", generator::products::decode::fault_names(o.faults))?;
        d.set_item("in_event", o.in_event)?;
        d.set_item("safe", o.is_safe())?;
        Ok(Some(d))
    }
}

/// Adds the evaluator's classes and functions to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Config>()?;
    m.add_class::<Evaluator>()?;
    m.add_function(wrap_pyfunction!(decode, m)?)?;
    Ok(())
}
