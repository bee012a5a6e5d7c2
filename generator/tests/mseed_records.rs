//! miniSEED input: FEMA records written as miniSEED counts (v2 int32, v2 Steim1, v3 Steim2)
//! read back through the common loader with the IMs of the original, channel selection, the
//! gain from the command line and from a station file, gaps, overlaps and duplicates, and
//! corrupt records that must name the file and the record's byte offset.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use generator::records::{self, mseed, ComponentChoice, MseedOptions, Record, RecordError};
use generator::spectra;
use miniseed_rs::{encode, EncodingFormat, MseedRecord, NanoTime, Samples};

/// Counts per m/s²: a 10 µm/s² step, the resolution of a 24-bit strong-motion digitiser.
const GAIN: f64 = 1e5;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mseed-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn kobe(component: &str) -> Option<Record> {
    let shared = common::shared_dir("the FEMA records")?;
    let p = shared.join(format!(
        "records/fema-p695-far-field/RSN1111_KOBE_{component}.AT2"
    ));
    Some(records::read_record(&p).unwrap())
}

/// The counts a digitiser of gain [`GAIN`] records: round(a g).
fn counts(r: &Record) -> Vec<i32> {
    r.acc.iter().map(|a| (a * GAIN).round() as i32).collect()
}

/// What the reader must return for these counts: counts / gain, minus the mean.
fn expected_acc(c: &[i32], gain: f64) -> Vec<f64> {
    let v: Vec<f64> = c.iter().map(|&c| c as f64 / gain).collect();
    let m = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| x - m).collect()
}

/// Start time `t` seconds after 2024-02-29 (day 60) 12:00:00 UTC, t < 12 h.
fn start(t_ns: i64) -> NanoTime {
    let s = t_ns.div_euclid(1_000_000_000);
    NanoTime {
        year: 2024,
        day: 60,
        hour: 12 + (s / 3600) as u8,
        minute: (s / 60 % 60) as u8,
        second: (s % 60) as u8,
        nanosecond: t_ns.rem_euclid(1_000_000_000) as u32,
    }
}

/// One channel as miniSEED records: (byte offset of each record, bytes).
fn write_channel(
    id: &str,
    c: &[i32],
    rate: f64,
    enc: EncodingFormat,
    v3: bool,
    chunk: usize,
) -> Vec<Vec<u8>> {
    let codes: Vec<&str> = id.split('.').collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let mut n = chunk.min(c.len() - i);
        loop {
            let base = if v3 {
                MseedRecord::new_v3()
            } else {
                MseedRecord::new().with_record_length(4096)
            };
            let rec = base
                .with_nslc(codes[0], codes[1], codes[2], codes[3])
                .with_start_time(start((i as f64 * 1e9 / rate).round() as i64))
                .with_sample_rate(rate)
                .with_encoding(enc)
                .with_samples(Samples::Int(c[i..i + n].to_vec()));
            match encode(&rec) {
                Ok(b) => {
                    out.push(b);
                    break;
                }
                Err(_) if n > 1 => n = n * 3 / 4,
                Err(e) => panic!("cannot encode: {e}"),
            }
        }
        i += n;
    }
    out
}

fn join(recs: &[Vec<u8>]) -> Vec<u8> {
    recs.concat()
}

fn gain_opts() -> MseedOptions {
    MseedOptions {
        gain: Some(GAIN),
        ..MseedOptions::default()
    }
}

#[test]
fn fema_record_as_int32_steim1_and_steim2_counts_gives_the_original_ims() {
    let Some(orig) = kobe("NIS000") else { return };
    let c = counts(&orig);
    let want = expected_acc(&c, GAIN);
    let d = tmp("roundtrip");
    let ims_orig = spectra::ims(&want, orig.dt);
    for (label, enc, v3, chunk) in [
        ("v2-int32", EncodingFormat::Int32, false, 1000),
        ("v2-steim1", EncodingFormat::Steim1, false, 1500),
        ("v3-steim2", EncodingFormat::Steim2, true, 1000),
    ] {
        let p = d.join(format!("kobe-{label}.mseed"));
        let recs = write_channel("XX.NIS..HNN", &c, 1.0 / orig.dt, enc, v3, chunk);
        assert!(recs.len() >= 3, "{label}: several records ({})", recs.len());
        std::fs::write(&p, join(&recs)).unwrap();
        let r = records::read_record_with(&p, &gain_opts()).unwrap();
        assert_eq!(r.len(), orig.len(), "{label}");
        assert!((r.dt - orig.dt).abs() < 1e-15, "{label}: dt {}", r.dt);
        assert_eq!(
            r.acc, want,
            "{label}: counts / gain - mean, sample by sample"
        );
        assert_eq!(r.meta.component.as_deref(), Some("XX.NIS..HNN"));
        assert!(
            r.meta
                .notes
                .iter()
                .any(|n| n.contains("2024-02-29T12:00:00.000000Z")),
            "{:?}",
            r.meta.notes
        );
        // the same samples give the same IMs, bit for bit
        let ims = spectra::ims(&r.acc, r.dt);
        assert_eq!(ims.values(), ims_orig.values(), "{label}");
    }
    // and the counts keep the original record's IMs within the quantisation: each sample is
    // within half a count of the original and so is the mean, so the centred samples differ
    // by at most one count (10 µm/s²)
    let m = orig.acc.iter().sum::<f64>() / orig.len() as f64;
    let centred: Vec<f64> = orig.acc.iter().map(|a| a - m).collect();
    let q = 1.0 / GAIN;
    let worst = centred
        .iter()
        .zip(&want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= q + 1e-12, "largest sample error {worst} m/s2");
    let a = spectra::ims(&centred, orig.dt).values();
    let b = ims_orig;
    assert!(
        (a[0] - b.pga).abs() <= q + 1e-12,
        "PGA {} vs {}",
        a[0],
        b.pga
    );
    for (k, (x, y)) in a.iter().zip(b.values()).enumerate() {
        // a response to an error of at most q per sample, relative to responses of a record
        // of PGA 4.7 m/s2: 1e-4 is 50 times q / PGA
        assert!(
            (x - y).abs() <= 1e-4 * x.abs(),
            "{}: {x} vs {y}",
            spectra::Ims::NAMES[k]
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_hand_made_int32_record_reads_its_counts_time_and_codes() {
    // a miniSEED 2 record laid out byte by byte from the SEED manual, without the crate's writer
    let mut b = vec![0u8; 512];
    b[..8].copy_from_slice(b"000001D ");
    b[8..20].copy_from_slice(b"BRG1 00HNEXX");
    b[20..22].copy_from_slice(&2024u16.to_be_bytes());
    b[22..24].copy_from_slice(&60u16.to_be_bytes()); // 29 February
    b[24] = 12;
    b[25] = 30;
    b[26] = 15;
    b[28..30].copy_from_slice(&2500u16.to_be_bytes()); // 0.25 s
    b[30..32].copy_from_slice(&4u16.to_be_bytes());
    b[32..34].copy_from_slice(&200i16.to_be_bytes());
    b[34..36].copy_from_slice(&1i16.to_be_bytes());
    b[39] = 1;
    b[44..46].copy_from_slice(&64u16.to_be_bytes());
    b[46..48].copy_from_slice(&48u16.to_be_bytes());
    b[48..50].copy_from_slice(&1000u16.to_be_bytes());
    b[52] = 3; // int32
    b[53] = 1; // big-endian
    b[54] = 9; // 512 bytes
    for (k, v) in [1000i32, -2000, 3000, 500].iter().enumerate() {
        b[64 + 4 * k..68 + 4 * k].copy_from_slice(&v.to_be_bytes());
    }
    let d = tmp("handmade");
    let p = d.join("one.mseed");
    std::fs::write(&p, &b).unwrap();
    let opts = MseedOptions {
        gain: Some(1000.0),
        ..MseedOptions::default()
    };
    let r = records::read_record_with(&p, &opts).unwrap();
    assert_eq!(r.dt, 0.005);
    // 1, -2, 3, 0.5 m/s2 minus their mean 0.625
    assert_eq!(r.acc, vec![0.375, -2.625, 2.375, -0.125]);
    assert_eq!(r.meta.component.as_deref(), Some("XX.BRG1.00.HNE"));
    assert_eq!(r.meta.station.as_deref(), Some("XX.BRG1"));
    assert!(
        r.meta
            .notes
            .iter()
            .any(|n| n.contains("2024-02-29T12:30:15.250000Z")),
        "{:?}",
        r.meta.notes
    );
    // without a gain: refused, naming the channel and the two ways to give one
    let e = records::read_record(&p).unwrap_err();
    assert!(matches!(e, RecordError::NoGain { .. }), "{e}");
    assert!(e.to_string().contains("XX.BRG1.00.HNE") && e.to_string().contains("--gain"));
    // a station file beside the record gives it
    std::fs::write(d.join(mseed::STATION_FILE), "# gains\nXX.BRG1.*.HN? 1000\n").unwrap();
    assert_eq!(records::read_record(&p).unwrap().acc, r.acc);
    let _ = std::fs::remove_dir_all(&d);
}

/// Two horizontal channels and a vertical one, their records interleaved.
fn three_channels(n: &Record, e: &Record) -> (Vec<u8>, Vec<i32>, Vec<i32>) {
    let (cn, ce) = (counts(n), counts(e));
    let cz: Vec<i32> = cn.iter().map(|c| c / 2).collect();
    let rate = 1.0 / n.dt;
    let rn = write_channel(
        "XX.NIS.00.HNN",
        &cn,
        rate,
        EncodingFormat::Steim2,
        false,
        2000,
    );
    let re = write_channel(
        "XX.NIS.00.HNE",
        &ce,
        rate,
        EncodingFormat::Steim2,
        false,
        2000,
    );
    let rz = write_channel(
        "XX.NIS.00.HNZ",
        &cz,
        rate,
        EncodingFormat::Steim2,
        false,
        2000,
    );
    let mut all = Vec::new();
    for k in 0..rn.len().max(re.len()).max(rz.len()) {
        for r in [&rz, &rn, &re] {
            if let Some(b) = r.get(k) {
                all.extend_from_slice(b);
            }
        }
    }
    (all, cn, ce)
}

#[test]
fn channels_are_selected_by_code_or_glob_and_folders_take_the_horizontals() {
    let (Some(n), Some(e)) = (kobe("NIS000"), kobe("NIS090")) else {
        return;
    };
    let (bytes, cn, ce) = three_channels(&n, &e);
    let d = tmp("channels");
    let p = d.join("NIS.mseed");
    std::fs::write(&p, &bytes).unwrap();
    let sel = |c: &str| MseedOptions {
        channel: Some(c.into()),
        gain: Some(GAIN),
        stations: None,
    };
    let r = records::read_record_with(&p, &sel("HNE")).unwrap();
    assert_eq!(r.acc, expected_acc(&ce, GAIN));
    let r = records::read_record_with(&p, &sel("XX.NIS.00.HNN")).unwrap();
    assert_eq!(r.acc, expected_acc(&cn, GAIN));
    // several channels where one record is read: refused with the list
    let e1 = records::read_record_with(&p, &sel("HN?")).unwrap_err();
    assert!(
        matches!(e1, RecordError::Ambiguous { count: 3, .. }),
        "{e1}"
    );
    assert!(e1.to_string().contains("XX.NIS.00.HNZ"), "{e1}");
    let e2 = records::read_record_with(&p, &sel("BH?")).unwrap_err();
    assert!(matches!(e2, RecordError::NoComponent { .. }), "{e2}");
    // all channels, in identifier order
    let all = records::read_components_with(&p, &gain_opts()).unwrap();
    let ids: Vec<_> = all
        .iter()
        .map(|r| r.meta.component.clone().unwrap())
        .collect();
    assert_eq!(ids, ["XX.NIS.00.HNE", "XX.NIS.00.HNN", "XX.NIS.00.HNZ"]);
    // a folder (the campaign's loader) with a station file: both horizontals, not HNZ
    std::fs::write(
        d.join(mseed::STATION_FILE),
        format!("XX.NIS.00.HN? {GAIN}\n"),
    )
    .unwrap();
    let f = records::read_folder(&d, ComponentChoice::Both).unwrap();
    let ids: Vec<_> = f
        .iter()
        .map(|r| r.meta.component.clone().unwrap())
        .collect();
    assert_eq!(ids, ["XX.NIS.00.HNE", "XX.NIS.00.HNN"]);
    assert_eq!(f[1].acc, expected_acc(&cn, GAIN));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn gaps_and_overlaps_are_refused_with_the_record_offset_and_duplicates_dropped() {
    let Some(n) = kobe("NIS000") else { return };
    let c = counts(&n);
    let recs = write_channel(
        "XX.NIS.00.HNN",
        &c,
        100.0,
        EncodingFormat::Int32,
        false,
        1000,
    );
    assert!(recs.len() >= 4);
    let d = tmp("gaps");
    let p = d.join("g.mseed");
    // record 1 left out: record 2, at byte offset len(record 0), starts 10 s late
    let mut gap = recs.clone();
    gap.remove(1);
    std::fs::write(&p, join(&gap)).unwrap();
    let e = records::read_record_with(&p, &gain_opts()).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, RecordError::Mseed { offset, .. } if offset == recs[0].len()),
        "{msg}"
    );
    assert!(
        msg.contains("gap of 10.000000 s") && msg.contains("g.mseed"),
        "{msg}"
    );
    // record 1 written twice: an exact duplicate, dropped and counted
    let mut dup = recs.clone();
    dup.insert(2, recs[1].clone());
    std::fs::write(&p, join(&dup)).unwrap();
    let r = records::read_record_with(&p, &gain_opts()).unwrap();
    assert_eq!(r.acc, expected_acc(&c, GAIN));
    assert!(
        r.meta.notes.iter().any(|s| s.contains("1 duplicate")),
        "{:?}",
        r.meta.notes
    );
    // record 1 with other samples at the same time: an overlap
    let mut changed = c.clone();
    changed[1000] += 7;
    let other = write_channel(
        "XX.NIS.00.HNN",
        &changed,
        100.0,
        EncodingFormat::Int32,
        false,
        1000,
    );
    let mut ovl = recs.clone();
    ovl.insert(2, other[1].clone());
    std::fs::write(&p, join(&ovl)).unwrap();
    let e = records::read_record_with(&p, &gain_opts()).unwrap_err();
    assert!(e.to_string().contains("overlap of 10.000000 s"), "{e}");
    // records out of order in the file are put in time order
    let mut shuffled = recs.clone();
    shuffled.swap(0, 2);
    std::fs::write(&p, join(&shuffled)).unwrap();
    let r = records::read_record_with(&p, &gain_opts()).unwrap();
    assert_eq!(r.acc, expected_acc(&c, GAIN));
    let _ = std::fs::remove_dir_all(&d);
}

/// A Steim-free int32 channel of `n` samples in 4096-byte records (no real record needed).
fn synthetic_records(n: usize, enc: EncodingFormat, v3: bool) -> Vec<Vec<u8>> {
    let c: Vec<i32> = (0..n)
        .map(|i| (5000.0 * (i as f64 * 0.07).sin()) as i32)
        .collect();
    write_channel("XX.BRG1.00.HNE", &c, 100.0, enc, v3, 900)
}

fn read_err(bytes: &[u8], name: &str) -> RecordError {
    let d = tmp(name);
    let p = d.join("bad.mseed");
    std::fs::write(&p, bytes).unwrap();
    let e = records::read_record_with(&p, &gain_opts()).unwrap_err();
    let _ = std::fs::remove_dir_all(&d);
    e
}

fn offset_of(e: &RecordError) -> usize {
    match e {
        RecordError::Mseed { offset, .. } => *offset,
        other => panic!("expected a miniSEED record error, got {other}"),
    }
}

#[test]
fn corrupt_records_name_the_byte_offset() {
    let recs = synthetic_records(2000, EncodingFormat::Steim2, false);
    let at1 = recs[0].len();
    let good = join(&recs);
    // truncated in the second record
    let e = read_err(&good[..at1 + 1000], "trunc");
    assert_eq!(offset_of(&e), at1, "{e}");
    assert!(e.to_string().contains("truncated"), "{e}");
    // a Steim frame word flipped in the second record: its samples no longer end on X_n
    let mut flip = good.clone();
    flip[at1 + 64 + 4 * 5] ^= 0x5a;
    let e = read_err(&flip, "flip");
    assert_eq!(offset_of(&e), at1, "{e}");
    // two 32-bit differences of 2^31 - 1 in a Steim1 frame: the sum leaves the i32 range
    // (a panic where the crate's overflow checks are on), and the record is refused
    let s1 = synthetic_records(2000, EncodingFormat::Steim1, false);
    let mut over = join(&s1);
    let at = s1[0].len() + 64;
    let mut control = u32::from_be_bytes(over[at..at + 4].try_into().unwrap());
    control |= (3 << 24) | (3 << 22);
    over[at..at + 4].copy_from_slice(&control.to_be_bytes());
    for w in [3, 4] {
        over[at + 4 * w..at + 4 * w + 4].copy_from_slice(&i32::MAX.to_be_bytes());
    }
    let e = read_err(&over, "overflow");
    assert_eq!(offset_of(&e), s1[0].len(), "{e}");
    // a blockette chain that points back at itself
    let mut looped = good.clone();
    looped[at1 + 50..at1 + 52].copy_from_slice(&48u16.to_be_bytes());
    let e = read_err(&looped, "loop");
    assert_eq!(offset_of(&e), at1, "{e}");
    assert!(e.to_string().contains("blockette chain"), "{e}");
    // a first blockette inside the fixed header
    let mut first = good.clone();
    first[at1 + 46..at1 + 48].copy_from_slice(&0u16.to_be_bytes());
    let e = read_err(&first, "first");
    assert_eq!(offset_of(&e), at1, "{e}");
    assert!(e.to_string().contains("fixed header"), "{e}");
    // record length 2^31
    let mut long = good.clone();
    long[at1 + 54] = 31;
    let e = read_err(&long, "pow");
    assert_eq!(offset_of(&e), at1, "{e}");
    // more samples declared than the payload holds (65535 in 4032 bytes of Steim2 > 6615)
    let mut many = good.clone();
    many[at1 + 30..at1 + 32].copy_from_slice(&u16::MAX.to_be_bytes());
    let e = read_err(&many, "count");
    assert_eq!(offset_of(&e), at1, "{e}");
    assert!(e.to_string().contains("65535 samples"), "{e}");
    // an unsupported encoding (Steim3)
    let mut enc = good.clone();
    enc[at1 + 52] = 19;
    let e = read_err(&enc, "enc");
    assert!(e.to_string().contains("Steim3"), "{e}");
    // garbage after the records
    let mut tail = good.clone();
    tail.extend_from_slice(b"this is no record, but text that follows the data");
    let e = read_err(&tail, "tail");
    assert_eq!(offset_of(&e), good.len(), "{e}");
}

#[test]
fn corrupt_v3_records_are_refused_before_any_allocation() {
    let recs = synthetic_records(2000, EncodingFormat::Steim2, true);
    let at1 = recs[0].len();
    let good = join(&recs);
    // a sample count of 4e9: refused by the framing (the payload holds a few thousand)
    let mut huge = good.clone();
    huge[at1 + 24..at1 + 28].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = read_err(&huge, "v3count");
    assert_eq!(offset_of(&e), at1, "{e}");
    // a payload length of 4 GB: beyond the record bound and the file
    let mut len = good.clone();
    len[at1 + 36..at1 + 40].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = read_err(&len, "v3len");
    assert_eq!(offset_of(&e), at1, "{e}");
    // one payload bit flipped: the CRC-32C catches it
    let mut flip = good.clone();
    let last = at1 + recs[1].len() - 1;
    flip[last] ^= 1;
    let e = read_err(&flip, "v3crc");
    assert_eq!(offset_of(&e), at1, "{e}");
    assert!(e.to_string().contains("CRC"), "{e}");
}

#[test]
fn any_truncation_or_byte_change_is_an_error_or_a_bounded_record_never_a_panic() {
    let good = join(&synthetic_records(1200, EncodingFormat::Steim1, false));
    let v3 = join(&synthetic_records(1200, EncodingFormat::Steim2, true));
    let p = Path::new("x.mseed");
    for bytes in [&good, &v3] {
        for cut in (0..bytes.len()).step_by(97) {
            let _ = mseed::parse(p, &bytes[..cut], &gain_opts());
        }
        // every header byte of the first and second record set to 0xff, then to 0
        for k in (0..64).chain(4096..4096 + 64) {
            for v in [0xffu8, 0] {
                let mut b = bytes.to_vec();
                if k < b.len() {
                    b[k] = v;
                }
                if let Ok(rs) = mseed::parse(p, &b, &gain_opts()) {
                    for r in rs {
                        assert!(r.len() <= 2 * 1200, "{} samples", r.len());
                        assert!(r.acc.iter().all(|a| a.is_finite()));
                    }
                }
            }
        }
    }
}

#[test]
fn the_cli_reads_mseed_with_gain_and_channel_and_exits_1_on_a_corrupt_record() {
    let (Some(n), Some(e)) = (kobe("NIS000"), kobe("NIS090")) else {
        return;
    };
    let (bytes, _, ce) = three_channels(&n, &e);
    let d = tmp("cli");
    let p = d.join("NIS.mseed");
    std::fs::write(&p, &bytes).unwrap();
    let ps = p.to_str().unwrap();
    let (ok, out, err) = common::generator(&[
        "ims",
        ps,
        "--channel",
        "XX.NIS.00.HNE",
        "--gain",
        "1e5",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let want = spectra::ims(&expected_acc(&ce, GAIN), 0.01);
    assert_eq!(v["ground"]["si"].as_f64().unwrap(), want.si);
    assert_eq!(v["ground"]["pga"].as_f64().unwrap(), want.pga);
    // replay through firmware_core reads the same channel, its gain from a station file
    std::fs::write(d.join("gains.txt"), format!("XX.NIS.00.HN? {GAIN}\n")).unwrap();
    let stations = d.join("gains.txt");
    let (ok, out, err) = common::generator(&[
        "device",
        "replay",
        ps,
        "--channel",
        "HNE",
        "--stations",
        stations.to_str().unwrap(),
        "--bridge-freq",
        "2.9",
        "--json",
    ]);
    assert!(ok, "{err}");
    let (ok2, out2, err2) = common::generator(&[
        "device",
        "replay",
        e.meta.source.as_ref().unwrap().to_str().unwrap(),
        "--bridge-freq",
        "2.9",
        "--json",
    ]);
    assert!(ok2, "{err2}");
    // the same messages as the original record: the counts change the samples by at most a
    // count, far below the sensor's 1e-4 m/s2 resolution, except through the removed mean
    assert_eq!(
        out.lines().count(),
        out2.lines().count(),
        "{out}\n---\n{out2}"
    );
    for (a, b) in out.lines().zip(out2.lines()) {
        let a: serde_json::Value = serde_json::from_str(a).unwrap();
        let b: serde_json::Value = serde_json::from_str(b).unwrap();
        for key in ["type", "level", "max_level", "faults"] {
            assert_eq!(a.get(key), b.get(key), "{key}: {a} vs {b}");
        }
        if let (Some(x), Some(y)) = (a["si_m"].as_f64(), b["si_m"].as_f64()) {
            assert!((x - y).abs() <= 1e-3 * y, "SI {x} vs {y}");
        }
    }
    // no channel chosen in a three-channel file: exit 1 and the list
    let out = Command::new(env!("CARGO_BIN_EXE_generator"))
        .args(["ims", ps, "--gain", "1e5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--channel") && err.contains("XX.NIS.00.HNZ"),
        "{err}"
    );
    // a corrupt record: exit 1, the file and the offset, no panic
    let mut bad = bytes.clone();
    bad[4096 + 54] = 40;
    let pb = d.join("bad.mseed");
    std::fs::write(&pb, &bad).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_generator"))
        .args([
            "spectrum",
            pb.to_str().unwrap(),
            "--channel",
            "HNE",
            "--gain",
            "1e5",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("bad.mseed: record at byte 4096"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // a malformed selector and a negative gain are option errors
    let (ok, _, err) = common::generator(&["ims", ps, "--channel", "XX.NIS.HNE", "--gain", "1e5"]);
    assert!(!ok && err.contains("NET.STA.LOC.CHA"), "{err}");
    let (ok, _, err) = common::generator(&["ims", ps, "--channel", "HNE", "--gain=-1"]);
    assert!(!ok && err.contains("--gain"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_v3_sample_period_written_as_a_negative_rate_is_read_as_a_period() {
    let rec = MseedRecord::new_v3()
        .with_nslc("XX", "BRG1", "", "HNE")
        .with_sample_rate(-0.005)
        .with_encoding(EncodingFormat::Int32)
        .with_samples(Samples::Int(vec![10, -10, 20, 0]));
    let d = tmp("period");
    let p = d.join("p.mseed");
    std::fs::write(&p, encode(&rec).unwrap()).unwrap();
    let opts = MseedOptions {
        gain: Some(10.0),
        ..MseedOptions::default()
    };
    let r = records::read_record_with(&p, &opts).unwrap();
    assert_eq!(r.dt, 0.005);
    assert_eq!(r.acc, vec![0.5, -1.5, 1.5, -0.5]);
    assert_eq!(r.meta.component.as_deref(), Some("XX.BRG1..HNE"));
    let _ = std::fs::remove_dir_all(&d);
}
