//! The baked fragility table: byte format, encoder and refusing decoder.
//!
//! Layout (little endian; full specification and stability promise in `tables/FORMAT.md`):
//!
//! ```text
//! offset  size  field
//! 0       4     magic  b"DRFT"
//! 4       2     format version (u16) = FORMAT_VERSION
//! 6       4     body length L (u32)
//! 10      L     body: postcard encoding of `Table`
//! 10+L    4     CRC32 (ISO-HDLC, the zlib/PNG polynomial) of bytes 0..10+L
//! ```
//!
//! Decoding refuses (error value, never a panic): short or over-long buffers, wrong magic,
//! another version, a CRC mismatch, a body that does not decode exactly, an SI definition other
//! than [`SiDefinition::REFERENCE`], invalid entries (empty, frequencies not strictly
//! increasing, non-finite values, β <= 0, censored > records), and any field outside its
//! physical bounds ([`Error::TableBounds`] naming the field, bounds in [`Table::check_bounds`]).

use heapless::{String, Vec};
use serde::{Deserialize, Serialize};

use crate::error::{Error, TableField};

const F_HZ: core::ops::RangeInclusive<f32> = 0.1..=20.0;
const LN_ALPHA: core::ops::RangeInclusive<f32> = -6.907_755..=4.605_17;
const BETA: core::ops::RangeInclusive<f32> = 0.01..=3.0;
const MEAN_SI_M: core::ops::RangeInclusive<f32> = 1e-3..=100.0;
const SPEED_KMH: core::ops::RangeInclusive<f32> = 0.0..=600.0;

/// Magic bytes at offset 0.
pub const MAGIC: [u8; 4] = *b"DRFT";
/// The one format version this firmware reads and writes.
pub const FORMAT_VERSION: u16 = 1;
/// Most frequency entries a table may hold.
pub const MAX_ENTRIES: usize = 64;
/// Largest encoded table, bytes (header, body at full capacity, CRC).
pub const MAX_TABLE_BYTES: usize = 2048;
/// Capacity of the name strings (bytes of UTF-8).
pub const NAME_CAPACITY: usize = 32;
const HEADER_BYTES: usize = 10;
const CRC_BYTES: usize = 4;
const CRC32: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// Quadrature rule of the SI integral.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Quadrature {
    /// Trapezoid rule on an evenly spaced period grid.
    Trapezoid,
}

/// Spectral velocity flavour integrated by SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum VelocityKind {
    /// Pseudo-velocity PSV = ω Sd.
    Pseudo,
}

/// Unit in which SI values (α, mean SI_L) are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum SiUnit {
    /// Metres ((m/s)·s).
    Metre,
}

/// The SI definition a table was made with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SiDefinition {
    /// Oscillator damping ratio.
    pub damping: f32,
    /// Shortest period, s.
    pub t_min_s: f32,
    /// Longest period, s.
    pub t_max_s: f32,
    /// Period step, s.
    pub t_step_s: f32,
    /// Number of periods.
    pub n_periods: u16,
    /// Quadrature rule.
    pub quadrature: Quadrature,
    /// Spectral velocity flavour.
    pub velocity: VelocityKind,
    /// Normalisation divisor of the integral (1 = none; the Japanese "SI value" would be 2.4).
    pub divisor: f32,
    /// Unit of SI values.
    pub unit: SiUnit,
}

impl SiDefinition {
    /// docs/METHOD.md section 10.2: 5 %, PSV, trapezoid on 0.10..2.50 s step 0.01 s (241 periods),
    /// no divisor, metres. The only definition this firmware accepts.
    pub const REFERENCE: Self = Self {
        damping: 0.05,
        t_min_s: 0.10,
        t_max_s: 2.50,
        t_step_s: 0.01,
        n_periods: 241,
        quadrature: Quadrature::Trapezoid,
        velocity: VelocityKind::Pseudo,
        divisor: 1.0,
        unit: SiUnit::Metre,
    };

    /// [`SiDefinition::REFERENCE`] in words: the text the generator writes beside the binary
    /// table (its JSON mirror), so that a reader who never decodes the binary knows the SI.
    pub const REFERENCE_TEXT: &'static str = "SI = trapezoid of PSV = omega Sd over T = 0.10..2.50 s, step 0.01 s (241 periods), 5 % damping, no 1/2.4 factor, metres";
}

/// How the fragility parameters were fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum FitMethod {
    /// ln α = mean ln SI_L, β = sample standard deviation (n-1), censored records dropped.
    Moments,
    /// Maximum likelihood with right-censored records.
    CensoredMle,
}

/// Campaign settings the table was produced with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// Name of the ground-motion set (e.g. "fema-p695-far-field").
    pub ground_set: String<NAME_CAPACITY>,
    /// Components used per record (1 or 2).
    pub components: u8,
    /// Bridge SDOF damping ratio.
    pub bridge_damping: f32,
    /// First PGA of the IDA, m/s².
    pub pga_start_mps2: f32,
    /// PGA step of the IDA, m/s².
    pub pga_step_mps2: f32,
    /// PGA cap (censoring), m/s².
    pub pga_cap_mps2: f32,
    /// Bisection refinements between the last safe and first derailing step.
    pub bisection_steps: u8,
    /// Integration step, s.
    pub dt_s: f32,
    /// Fit method.
    pub fit: FitMethod,
}

/// One bridge frequency of the table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Bridge frequency, Hz.
    pub f_hz: f32,
    /// ln α, α in m.
    pub ln_alpha: f32,
    /// β (> 0).
    pub beta: f32,
    /// Records that entered the fit.
    pub n_records: u16,
    /// Of which right-censored (never derailed below the cap).
    pub n_censored: u16,
    /// Mean critical deck SI, m.
    pub mean_si_l_m: f32,
}

/// A decoded (or to-be-encoded) fragility table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// SI definition; must equal [`SiDefinition::REFERENCE`].
    pub definition: SiDefinition,
    /// Vehicle parameter set name.
    pub vehicle: String<NAME_CAPACITY>,
    /// Track parameter set name.
    pub track: String<NAME_CAPACITY>,
    /// Train speed, km/h.
    pub speed_kmh: f32,
    /// Derailment criterion: maximum wheel lift, m (0.028).
    pub wheel_lift_m: f32,
    /// Campaign settings.
    pub campaign: Campaign,
    /// SHA-256 of the input records.
    pub records_sha256: [u8; 32],
    /// Entries by strictly increasing frequency.
    pub entries: Vec<Entry, MAX_ENTRIES>,
}

/// Name of the vehicle, track and ground set of [`Table::invented`] (feature `testing`).
#[cfg(any(test, feature = "testing"))]
pub const INVENTED_NAME: &str = "TEST-invented";

impl Table {
    /// A table with the given entries under an invented header, for tests, examples and bench
    /// devices: vehicle, track and ground set [`INVENTED_NAME`], 300 km/h, 28 mm wheel lift,
    /// one component, 5 % bridge damping, IDA 1.0 + 0.1 m/s² steps capped at 20 m/s², no
    /// bisection, dt 1e-4 s, moment fit, record hash all zero. The entries are the caller's
    /// (invented) values, never results. A fixture: only with the feature `testing`.
    #[cfg(any(test, feature = "testing"))]
    pub fn invented(entries: Vec<Entry, MAX_ENTRIES>) -> Table {
        let name = || String::try_from(INVENTED_NAME).unwrap_or_default();
        Table {
            definition: SiDefinition::REFERENCE,
            vehicle: name(),
            track: name(),
            speed_kmh: 300.0,
            wheel_lift_m: 0.028,
            campaign: Campaign {
                ground_set: name(),
                components: 1,
                bridge_damping: 0.05,
                pga_start_mps2: 1.0,
                pga_step_mps2: 0.1,
                pga_cap_mps2: 20.0,
                bisection_steps: 0,
                dt_s: 1e-4,
                fit: FitMethod::Moments,
            },
            records_sha256: [0; 32],
            entries,
        }
    }

    /// [`Table::invented`] with the same α (m) and β at 0.5 and 5 Hz, two records each (the
    /// fewest the bounds accept): a table for exercising and measuring the code.
    #[cfg(any(test, feature = "testing"))]
    pub fn invented_flat(alpha_m: f32, beta: f32) -> Table {
        let mut entries = Vec::new();
        for f_hz in [0.5, 5.0] {
            let e = Entry {
                f_hz,
                ln_alpha: libm::logf(alpha_m),
                beta,
                n_records: 2,
                n_censored: 0,
                mean_si_l_m: alpha_m,
            };
            // two entries always fit
            let _ = entries.push(e);
        }
        Table::invented(entries)
    }

    /// [`Table::invented`] at f = 0.5..5 Hz in steps of 0.25 Hz with α = 0.25 + 0.04 f m and
    /// β = 0.35 + 0.05 sin f, 22 records each: the TEST table of the end-to-end tests and of
    /// the C and Cortex-M4 examples when no baked table exists.
    #[cfg(any(test, feature = "testing"))]
    pub fn invented_sloped() -> Table {
        let mut entries = Vec::new();
        for i in 0..19u8 {
            let f = 0.5 + 0.25 * f64::from(i);
            let alpha = 0.25 + 0.04 * f;
            let e = Entry {
                f_hz: f as f32,
                ln_alpha: libm::log(alpha) as f32,
                beta: (0.35 + 0.05 * libm::sin(f)) as f32,
                n_records: 22,
                n_censored: 0,
                mean_si_l_m: alpha as f32,
            };
            // 19 entries fit MAX_ENTRIES
            let _ = entries.push(e);
        }
        Table::invented(entries)
    }

    /// Checks definition and entries (the checks [`Table::decode`] applies after the CRC).
    pub fn validate(&self) -> Result<(), Error> {
        if self.definition != SiDefinition::REFERENCE {
            return Err(Error::TableDefinition);
        }
        if self.entries.is_empty() {
            return Err(Error::TableEntries);
        }
        let mut prev = f32::NEG_INFINITY;
        for e in &self.entries {
            let finite = e.f_hz.is_finite()
                && e.ln_alpha.is_finite()
                && e.beta.is_finite()
                && e.mean_si_l_m.is_finite();
            if !finite || e.f_hz <= prev || e.beta <= 0.0 || e.n_censored > e.n_records {
                return Err(Error::TableEntries);
            }
            prev = e.f_hz;
        }
        self.check_bounds().map_err(Error::TableBounds)
    }

    /// Checks the physical bounds of the table fields after the CRC (a table can be framed
    /// correctly and still be absurd). Each range is wide enough for any bridge, vehicle and
    /// ground-motion set the method covers and narrow enough to refuse values that would make
    /// the alarms meaningless:
    ///
    /// | field | bounds | why |
    /// |---|---|---|
    /// | `f_hz` | 0.1..=20 Hz | lateral bridge frequencies; the evaluator uses 0.5..=5 |
    /// | `ln_alpha` | ln 1e-3..=ln 100 (α in m) | a median critical deck SI of 1 mm is sensor noise; 100 m is ten times the largest median of the campaign tables (9 m) |
    /// | `beta` | 0.01..=3 | lognormal dispersions of fragility fits are 0.1..1; 1e-45 is a step function, 3 spans a factor 20 per σ |
    /// | `n_records` | >= 2, `n_censored < n_records` | a dispersion needs two records, a median one that derailed |
    /// | `mean_si_l_m` | 1e-3..=100 m | as α |
    /// | `speed_kmh` | 0..=600 km/h | standing to above the rail speed record |
    /// | `wheel_lift_m` | (0, 0.1] m | the criterion is a lift of centimetres (flange height) |
    /// | campaign | 1..=2 components, damping (0, 0.5], 0 < PGA start, step; start <= cap <= 1000 m/s², dt in (0, 0.01] s | settings that ran |
    ///
    /// Every field is checked to be finite (a range test refuses NaN).
    /// Returns the first field outside its bounds.
    pub fn check_bounds(&self) -> Result<(), TableField> {
        fn check(ok: bool, f: TableField) -> Result<(), TableField> {
            if ok {
                Ok(())
            } else {
                Err(f)
            }
        }
        for e in &self.entries {
            check(F_HZ.contains(&e.f_hz), TableField::Frequency)?;
            check(LN_ALPHA.contains(&e.ln_alpha), TableField::LnAlpha)?;
            check(BETA.contains(&e.beta), TableField::Beta)?;
            check(
                e.n_records >= 2 && e.n_censored < e.n_records,
                TableField::Records,
            )?;
            check(MEAN_SI_M.contains(&e.mean_si_l_m), TableField::MeanSi)?;
        }
        check(SPEED_KMH.contains(&self.speed_kmh), TableField::Speed)?;
        check(
            self.wheel_lift_m > 0.0 && self.wheel_lift_m <= 0.1,
            TableField::WheelLift,
        )?;
        let c = &self.campaign;
        let campaign_ok = (1..=2).contains(&c.components)
            && c.bridge_damping > 0.0
            && c.bridge_damping <= 0.5
            && c.pga_start_mps2 > 0.0
            && c.pga_step_mps2 > 0.0
            && c.pga_start_mps2 <= c.pga_cap_mps2
            && c.pga_cap_mps2 <= 1000.0
            && c.dt_s > 0.0
            && c.dt_s <= 0.01;
        check(campaign_ok, TableField::Campaign)
    }

    /// Decodes and validates a table from exactly its bytes.
    pub fn decode(bytes: &[u8]) -> Result<Self, Error> {
        let header = bytes.get(..HEADER_BYTES).ok_or(Error::TableTruncated)?;
        if header.get(..4) != Some(&MAGIC[..]) {
            return Err(Error::TableBadMagic);
        }
        let version = match header.get(4..6) {
            Some(&[a, b]) => u16::from_le_bytes([a, b]),
            _ => return Err(Error::TableTruncated),
        };
        if version != FORMAT_VERSION {
            return Err(Error::TableVersion);
        }
        let len = match header.get(6..10) {
            Some(&[a, b, c, d]) => u32::from_le_bytes([a, b, c, d]) as usize,
            _ => return Err(Error::TableTruncated),
        };
        let body_end = HEADER_BYTES.checked_add(len).ok_or(Error::TableTruncated)?;
        let total = body_end
            .checked_add(CRC_BYTES)
            .ok_or(Error::TableTruncated)?;
        if bytes.len() < total {
            return Err(Error::TableTruncated);
        }
        if bytes.len() > total {
            return Err(Error::TableLength);
        }
        let covered = bytes.get(..body_end).ok_or(Error::TableTruncated)?;
        let stored = match bytes.get(body_end..total) {
            Some(&[a, b, c, d]) => u32::from_le_bytes([a, b, c, d]),
            _ => return Err(Error::TableTruncated),
        };
        if CRC32.checksum(covered) != stored {
            return Err(Error::TableBadCrc);
        }
        let body = bytes
            .get(HEADER_BYTES..body_end)
            .ok_or(Error::TableTruncated)?;
        let (table, rest): (Table, &[u8]) =
            postcard::take_from_bytes(body).map_err(|_| Error::TableBody)?;
        if !rest.is_empty() {
            return Err(Error::TableBody);
        }
        table.validate()?;
        Ok(table)
    }

    /// Validates and encodes into `out`; returns the number of bytes written.
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, Error> {
        self.validate()?;
        let body_len = {
            let body = out.get_mut(HEADER_BYTES..).ok_or(Error::BufferTooSmall)?;
            postcard::to_slice(self, body)
                .map_err(|_| Error::BufferTooSmall)?
                .len()
        };
        let body_end = HEADER_BYTES
            .checked_add(body_len)
            .ok_or(Error::BufferTooSmall)?;
        let total = body_end
            .checked_add(CRC_BYTES)
            .ok_or(Error::BufferTooSmall)?;
        if out.len() < total {
            return Err(Error::BufferTooSmall);
        }
        let len32 = u32::try_from(body_len).map_err(|_| Error::BufferTooSmall)?;
        put(out, 0, &MAGIC)?;
        put(out, 4, &FORMAT_VERSION.to_le_bytes())?;
        put(out, 6, &len32.to_le_bytes())?;
        let crc = CRC32.checksum(out.get(..body_end).ok_or(Error::BufferTooSmall)?);
        put(out, body_end, &crc.to_le_bytes())?;
        Ok(total)
    }
}

/// Copies `src` into `out` at `at`, or `BufferTooSmall`.
fn put(out: &mut [u8], at: usize, src: &[u8]) -> Result<(), Error> {
    let end = at.checked_add(src.len()).ok_or(Error::BufferTooSmall)?;
    out.get_mut(at..end)
        .ok_or(Error::BufferTooSmall)?
        .copy_from_slice(src);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test table built explicitly here: its α, β values are invented for testing the format,
    /// they are not campaign results.
    pub(crate) fn test_table() -> Table {
        let mut entries = Vec::new();
        for i in 0..19u16 {
            let f = 0.5 + 0.25 * f32::from(i);
            entries
                .push(Entry {
                    f_hz: f,
                    ln_alpha: (0.2 + 0.02 * f).ln(),
                    beta: 0.3 + 0.01 * f,
                    n_records: 22,
                    n_censored: i % 3,
                    mean_si_l_m: 0.2 + 0.02 * f,
                })
                .unwrap();
        }
        // distinct names and a non-zero hash: a round trip that mixed them up would show
        let mut t = Table::invented(entries);
        t.vehicle = String::try_from("test-vehicle").unwrap();
        t.track = String::try_from("test-track").unwrap();
        t.campaign.ground_set = String::try_from("test-set").unwrap();
        t.records_sha256 = [7; 32];
        t
    }

    /// The words state the numbers of the definition the firmware accepts: a change of one
    /// without the other fails here.
    #[test]
    fn the_reference_text_states_the_reference_definition() {
        let d = SiDefinition::REFERENCE;
        let t = SiDefinition::REFERENCE_TEXT;
        let expect = [
            std::format!("T = {:.2}..{:.2} s", d.t_min_s, d.t_max_s),
            std::format!("step {:.2} s", d.t_step_s),
            std::format!("({} periods)", d.n_periods),
            std::format!("{} % damping", libm::roundf(d.damping * 100.0)),
            "no 1/2.4 factor".into(),
            "metres".into(),
            "trapezoid of PSV".into(),
        ];
        for e in &expect {
            assert!(t.contains(e.as_str()), "`{t}` does not say `{e}`");
        }
        assert_eq!(d.divisor, 1.0);
        assert_eq!(d.quadrature, Quadrature::Trapezoid);
        assert_eq!(d.velocity, VelocityKind::Pseudo);
        assert_eq!(d.unit, SiUnit::Metre);
    }

    #[test]
    fn round_trip_and_refusals() {
        let t = test_table();
        let mut buf = [0u8; MAX_TABLE_BYTES];
        let n = t.encode(&mut buf).unwrap();
        let bytes = &buf[..n];
        assert_eq!(&bytes[..4], b"DRFT");
        let d = Table::decode(bytes).unwrap();
        assert_eq!(d, t);
        let mut again = [0u8; MAX_TABLE_BYTES];
        let m = d.encode(&mut again).unwrap();
        assert_eq!(&again[..m], bytes);
        // truncated
        assert_eq!(Table::decode(&bytes[..n - 1]), Err(Error::TableTruncated));
        assert_eq!(Table::decode(&bytes[..3]), Err(Error::TableTruncated));
        // trailing byte
        let mut long = bytes.to_vec();
        long.push(0);
        assert_eq!(Table::decode(&long), Err(Error::TableLength));
        // flipped bit anywhere after the header fields
        for byte in 10..n {
            let mut c = bytes.to_vec();
            c[byte] ^= 0x10;
            assert_eq!(Table::decode(&c), Err(Error::TableBadCrc), "byte {byte}");
        }
        // wrong version
        let mut c = bytes.to_vec();
        c[4] = 2;
        assert_eq!(Table::decode(&c), Err(Error::TableVersion));
        // wrong magic
        let mut c = bytes.to_vec();
        c[0] = b'X';
        assert_eq!(Table::decode(&c), Err(Error::TableBadMagic));
    }

    extern crate std;
    use std::vec::Vec as StdVec;

    #[test]
    fn foreign_definition_is_refused_even_with_a_good_crc() {
        let mut t = test_table();
        t.definition.damping = 0.02;
        let mut buf = [0u8; MAX_TABLE_BYTES];
        assert_eq!(t.encode(&mut buf), Err(Error::TableDefinition));
        // Forge a correctly framed table with 2 % damping: encode the valid one, then patch
        // the damping field (the first 4 body bytes) and recompute the CRC.
        let t = test_table();
        let n = t.encode(&mut buf).unwrap();
        let mut c: StdVec<u8> = buf[..n].to_vec();
        c[10..14].copy_from_slice(&0.02f32.to_le_bytes());
        let crc = CRC32.checksum(&c[..n - 4]);
        c[n - 4..].copy_from_slice(&crc.to_le_bytes());
        assert_eq!(Table::decode(&c), Err(Error::TableDefinition));
    }

    /// The layout promised in tables/FORMAT.md, derived by hand (IEEE-754 bytes of the f32
    /// values, postcard varints), not from the encoder's output.
    #[test]
    fn definition_block_has_the_documented_bytes() {
        let t = test_table();
        let mut buf = [0u8; MAX_TABLE_BYTES];
        let n = t.encode(&mut buf).unwrap();
        assert_eq!(&buf[0..6], &[b'D', b'R', b'F', b'T', 1, 0]);
        assert_eq!(
            u32::from_le_bytes(buf[6..10].try_into().unwrap()) as usize,
            n - 14
        );
        let def: [u8; 24] = [
            0xCD, 0xCC, 0x4C, 0x3D, // damping 0.05
            0xCD, 0xCC, 0xCC, 0x3D, // t_min 0.10 s
            0x00, 0x00, 0x20, 0x40, // t_max 2.50 s
            0x0A, 0xD7, 0x23, 0x3C, // t_step 0.01 s
            0xF1, 0x01, // n_periods 241 (varint)
            0x00, // Quadrature::Trapezoid
            0x00, // VelocityKind::Pseudo
            0x00, 0x00, 0x80, 0x3F, // divisor 1.0
        ];
        assert_eq!(&buf[10..34], &def);
        assert_eq!(buf[34], 0x00, "SiUnit::Metre");
        assert_eq!(buf[35] as usize, "test-vehicle".len());
        // CRC32/ISO-HDLC check value
        assert_eq!(CRC32.checksum(b"123456789"), 0xCBF4_3926);
    }

    /// The body re-framed with a correct header and CRC: only the validation can refuse it.
    fn framed(t: &Table) -> StdVec<u8> {
        let mut body = [0u8; MAX_TABLE_BYTES];
        let n = postcard::to_slice(t, &mut body).unwrap().len();
        let mut c = b"DRFT".to_vec();
        c.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        c.extend_from_slice(&(n as u32).to_le_bytes());
        c.extend_from_slice(&body[..n]);
        let crc = CRC32.checksum(&c);
        c.extend_from_slice(&crc.to_le_bytes());
        c
    }

    /// Tables that pass the CRC but are physically absurd are refused, naming the field.
    #[test]
    fn absurd_tables_with_a_good_crc_are_refused() {
        type Edit = fn(&mut Table);
        let cases: [(Edit, TableField); 8] = [
            (|t| t.entries[2].ln_alpha = 60.0, TableField::LnAlpha),
            (|t| t.entries[2].beta = 1e-45, TableField::Beta),
            (|t| t.entries[0].beta = 4.0, TableField::Beta),
            (|t| t.speed_kmh = f32::NAN, TableField::Speed),
            (|t| t.entries[3].n_records = 0, TableField::Records),
            (|t| t.entries[5].mean_si_l_m = -0.2, TableField::MeanSi),
            (|t| t.entries[0].f_hz = 0.01, TableField::Frequency),
            (|t| t.campaign.dt_s = f32::INFINITY, TableField::Campaign),
        ];
        assert!(Table::decode(&framed(&test_table())).is_ok());
        for (edit, field) in cases {
            let mut t = test_table();
            edit(&mut t);
            assert_eq!(t.validate(), Err(Error::TableBounds(field)));
            assert_eq!(
                Table::decode(&framed(&t)),
                Err(Error::TableBounds(field)),
                "{field:?}"
            );
        }
    }

    #[test]
    fn invalid_entries_are_refused() {
        let mut buf = [0u8; MAX_TABLE_BYTES];
        let mut t = test_table();
        t.entries[3].beta = 0.0;
        assert_eq!(t.encode(&mut buf), Err(Error::TableEntries));
        let mut t = test_table();
        t.entries[4].f_hz = t.entries[3].f_hz;
        assert_eq!(t.encode(&mut buf), Err(Error::TableEntries));
        let mut t = test_table();
        t.entries.clear();
        assert_eq!(t.encode(&mut buf), Err(Error::TableEntries));
        let t = test_table();
        assert_eq!(t.encode(&mut buf[..20]), Err(Error::BufferTooSmall));
    }
}
