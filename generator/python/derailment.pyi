"""Derailment fragility of trains on railway bridges: intensity measures, response spectra,
running SI, the baked fragility table and the device's streaming evaluator (Rust, pyo3).

Accelerations are in m/s², times in s, SI in m. An acceleration argument is a 1-D float64
numpy array (with ``dt``) or an obspy ``Trace`` (float data in m/s², ``stats.delta`` as dt).
Other dtypes raise ``TypeError``; NaN, infinities, empty arrays and dt <= 0 (or > 1 s) raise
``ValueError``. Computations release the GIL.
"""

from os import PathLike
from typing import Any, Optional, Union, overload

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
Signal = Any  # numpy float64 array or obspy.Trace
Message = dict[str, Any]

G: float
"""Standard gravity, 9.80665 m/s² (the readers' g)."""

def read_record(path: Union[str, PathLike[str]]) -> tuple[F64, float, dict[str, Any]]:
    """Reads one record (PEER .AT2, FEMA two-column text in g, ELCENTRO.DAT, K-NET/KiK-net,
    JMA CSV: its first component), format detected from the content.

    Returns (acc in m/s², dt in s, meta) with meta keys name, source, format, unit, component,
    event, station, magnitude, number, notes. OSError if unreadable, ValueError (file:line:
    reason) if malformed."""

def read_components(path: Union[str, PathLike[str]]) -> list[tuple[F64, float, dict[str, Any]]]:
    """Every component of a record file (three for the JMA CSV)."""

def ims(
    acc: Signal,
    dt: Optional[float] = None,
    pga: Optional[float] = None,
    bridge_freq: Optional[float] = None,
    damping: float = 0.05,
    bridge_damping: float = 0.05,
) -> dict[str, float]:
    """Intensity measures: pga, pgv, pgd, psa, psv, psd, si, asi (ground; SI = ∫ PSV dT over
    0.10..2.50 s, trapezoid on 241 periods, no 1/2.4) and, with bridge_freq (Hz), the deck
    IMs pda, pdv, pdd, psa_d, psv_d, psd_d, si_d, asi_d of the bridge SDOF's absolute deck
    motion. pga (m/s²) scales the record first; the factor is under 'scale'."""

def spectrum(
    acc: Signal,
    dt: Optional[float] = None,
    periods: Optional[F64] = None,
    damping: float = 0.05,
) -> tuple[F64, F64, F64]:
    """(Sd in m, PSV in m/s, PSA in m/s²) at each period (s; default 0.05..5.00 s step 0.01),
    exact Nigam-Jennings recursion, peaks over the samples."""

def running_si(acc: Signal, dt: Optional[float] = None, damping: float = 0.05) -> F64:
    """SI (m) after each sample, each Sd the peak so far; the last value is ims()['si']."""

def si_periods() -> F64:
    """The 241 SI periods 0.10..2.50 s."""

def peak_periods() -> F64:
    """The 496 peak-spectrum periods 0.05..5.00 s."""

class FragilityTable:
    """A baked .drft table (decoded and checked by firmware_core): lognormal α (median
    critical deck SI, m) and β per bridge frequency, ln α and β interpolated linearly."""

    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> "FragilityTable":
        """Reads a table file; OSError if unreadable, ValueError with firmware_core's reason
        if refused (CRC, definition, bounds)."""
    @staticmethod
    def from_bytes(data: bytes) -> "FragilityTable": ...
    def alpha_beta(self, f_hz: float) -> tuple[float, float]:
        """(α in m, β) at bridge frequency f_hz; ValueError outside the table."""
    @overload
    def pf(self, si: float, f_hz: float) -> float: ...
    @overload
    def pf(self, si: F64, f_hz: float) -> F64: ...
    def pf(self, si: Union[float, F64], f_hz: float) -> Union[float, F64]:
        """p_f = Φ((ln SI − ln α)/β) at deck SI si (m, >= 0)."""
    @property
    def frequencies(self) -> list[float]: ...
    @property
    def entries(self) -> list[dict[str, float]]:
        """f_hz, alpha_m, beta, n_records, n_censored, mean_si_l_m per entry."""
    @property
    def vehicle(self) -> str: ...
    @property
    def track(self) -> str: ...
    @property
    def speed_kmh(self) -> float: ...
    @property
    def wheel_lift_m(self) -> float: ...

class Config:
    """Evaluator configuration; the defaults are those of `generator device replay`."""

    bridge_freq: float
    mode: str
    bridge_damping: float
    rate_hz: float
    lsb_mps2: float
    full_scale_counts: int
    saturation_counts: int
    caution_pf: float
    stop_pf: float
    trigger_mps2: float
    quiet_s: float
    stuck_s: float
    offset_limit_mps2: float
    offset_tau_s: float
    fault_hold_s: float
    def __init__(
        self,
        bridge_freq: float,
        mode: str = "deck",
        bridge_damping: float = ...,
        rate_hz: float = ...,
        lsb_mps2: float = ...,
        full_scale_counts: int = ...,
        saturation_counts: Optional[int] = None,
        caution_pf: float = ...,
        stop_pf: float = ...,
        trigger_mps2: float = ...,
        quiet_s: float = ...,
        stuck_s: float = ...,
        offset_limit_mps2: float = ...,
        offset_tau_s: float = ...,
        fault_hold_s: Optional[float] = None,
    ) -> None:
        """Defaults: those of `generator device replay` (firmware_core's; `generator device replay --help`
        lists them); saturation_counts defaults to full_scale_counts, fault_hold_s to quiet_s."""

class Evaluator:
    """firmware_core's streaming evaluator (fixed point, 33 oscillators, one bridge)."""

    def __init__(self, table: FragilityTable, config: Union[Config, dict[str, Any]]) -> None:
        """ValueError with firmware_core's reason if the configuration is refused."""
    def push(self, counts: npt.NDArray[np.int32]) -> list[Message]:
        """Pushes int32 sensor counts, draining the queue after each sample; returns the
        messages sent, decoded back from their frames (as decode() returns them)."""
    def take_frames(self) -> bytes:
        """The COBS frame bytes sent since the last call."""
    @property
    def si_m(self) -> float: ...
    @property
    def p_f(self) -> float: ...
    @property
    def sample_index(self) -> int: ...
    @property
    def dropped_messages(self) -> int: ...
    @property
    def thresholds_m(self) -> tuple[float, float]: ...
    @property
    def alpha_beta(self) -> tuple[float, float]: ...
    @property
    def state(self) -> Optional[dict[str, Any]]:
        """level, faults, in_event, safe after the last sample (None before any)."""

def decode(frames: bytes, rate_hz: Optional[float] = None) -> list[Message]:
    """Decodes a frame stream into dicts (type and fields, t_s with rate_hz); a frame that
    does not decode is {'type': 'error', 'offset': ..., 'reason': ...}."""
