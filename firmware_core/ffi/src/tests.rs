//! The C ABI against the Rust evaluator it wraps, and its refusals.
#![allow(unsafe_code)]

use super::*;
use firmware_core::table::{Table, MAX_TABLE_BYTES};

/// A test table built here with invented α = 0.3 m, β = 0.4 (exercises the code only).
fn table_bytes() -> Vec<u8> {
    let t = Table::invented_flat(0.3, 0.4);
    let mut buf = [0u8; MAX_TABLE_BYTES];
    let n = t.encode(&mut buf).unwrap();
    buf[..n].to_vec()
}

/// A 1 Hz sine growing from 0 to 2 m/s² over 30 s, then 12 s of ±1 count (1e-4 m/s²/count).
fn signal() -> Vec<i32> {
    (0..4200)
        .map(|i| {
            if i >= 3000 {
                return if i % 2 == 0 { 1 } else { -1 };
            }
            let t = f64::from(i) / 100.0;
            (2.0 * t / 30.0 * (2.0 * std::f64::consts::PI * t).sin() / 1e-4).round() as i32
        })
        .collect()
}

#[test]
fn c_abi_gives_the_same_outputs_and_frames_as_the_rust_evaluator() {
    let bytes = table_bytes();
    let mut cfg = drft_default_config();
    cfg.mode = DRFT_MODE_GROUND;
    cfg.n_bridges = 3;
    cfg.bridge_freq_hz[..3].copy_from_slice(&[1.0, 2.0, 4.5]);
    // the Rust side, directly
    let table = Table::decode(&bytes).unwrap();
    let mut rust = Evaluator::<N, 3>::new(&config::<3>(&cfg, Mode::Ground), &table).unwrap();
    // the C side, in caller storage
    let mut storage = vec![0u64; drft_storage_size().div_ceil(8)];
    let mut ev: *mut DrftEvaluator = core::ptr::null_mut();
    let rc = unsafe {
        drft_init(
            storage.as_mut_ptr().cast(),
            storage.len() * 8,
            bytes.as_ptr(),
            bytes.len(),
            &cfg,
            &mut ev,
        )
    };
    assert_eq!(rc, 0);
    let (mut frames_c, mut frames_r) = (Vec::new(), Vec::new());
    let mut buf = [0u8; DRFT_MAX_FRAME];
    let mut max_level = 0;
    for s in signal() {
        let o = unsafe { drft_push(ev, s) };
        let r = rust.push(s);
        assert_eq!(o, output(r));
        max_level = max_level.max(o.level);
        loop {
            let mut n = 0usize;
            let k = unsafe { drft_next_frame(ev, buf.as_mut_ptr(), buf.len(), &mut n) };
            assert!(k >= 0);
            if k == 0 {
                break;
            }
            frames_c.extend_from_slice(&buf[..n]);
        }
        while let Some(m) = rust.next_message() {
            let n = message::encode(&m, &mut buf).unwrap();
            frames_r.extend_from_slice(&buf[..n]);
        }
    }
    assert_eq!(max_level, 2, "the signal reaches the stop level");
    assert!(frames_c.len() > 100);
    assert_eq!(frames_c, frames_r);
    let mut st = DrftStatus {
        sample: 0,
        channel: 0,
        level: 0,
        faults: 0,
        in_event: 0,
        si_m: 0.0,
        p_f: 0.0,
        asi_mps: 0.0,
        psa_mps2: 0.0,
        peak_deck_mps2: 0.0,
    };
    assert_eq!(unsafe { drft_status(ev, 2, &mut st) }, 0);
    assert_eq!(st, status(rust.status(2).unwrap()));
    assert_eq!(unsafe { drft_status(ev, 3, &mut st) }, DRFT_ERR_CHANNEL);
    assert_eq!(unsafe { drft_sample_index(ev) }, 4200);
    assert_eq!(unsafe { drft_dropped_messages(ev) }, 0);
}

#[test]
fn storage_holds_the_largest_evaluator() {
    let big = size_of::<Evaluator<N, 16>>();
    assert!(drft_storage_size() >= big && drft_storage_size() <= big + 16);
    assert!(drft_storage_align() <= 16);
    eprintln!("drft_storage_size() = {} bytes", drft_storage_size());
}

#[test]
fn refusals_are_error_codes() {
    let bytes = table_bytes();
    let cfg = drft_default_config();
    let mut ev: *mut DrftEvaluator = core::ptr::null_mut();
    let mut bad = bytes.clone();
    bad[20] ^= 1;
    let rc = unsafe { drft_create(bad.as_ptr(), bad.len(), &cfg, &mut ev) };
    assert_eq!(rc, core_code(Error::TableBadCrc));
    assert!(ev.is_null());
    let text = unsafe { core::ffi::CStr::from_ptr(drft_error_text(rc)) };
    assert_eq!(text.to_str().unwrap(), "table CRC32 mismatch");
    let mut c = cfg;
    c.n_bridges = 17;
    assert_eq!(
        unsafe { drft_create(bytes.as_ptr(), bytes.len(), &c, &mut ev) },
        DRFT_ERR_BRIDGES
    );
    c = cfg;
    c.n_bridges = 2;
    assert_eq!(
        unsafe { drft_create(bytes.as_ptr(), bytes.len(), &c, &mut ev) },
        core_code(Error::DeckModeNeedsOneBridge)
    );
    c = cfg;
    c.mode = 7;
    assert_eq!(
        unsafe { drft_create(bytes.as_ptr(), bytes.len(), &c, &mut ev) },
        DRFT_ERR_MODE
    );
    assert_eq!(
        unsafe { drft_create(core::ptr::null(), 0, &cfg, &mut ev) },
        DRFT_ERR_NULL
    );
    let mut small = [0u64; 4];
    assert_eq!(
        unsafe {
            drft_init(
                small.as_mut_ptr().cast(),
                32,
                bytes.as_ptr(),
                bytes.len(),
                &cfg,
                &mut ev,
            )
        },
        DRFT_ERR_STORAGE
    );
    assert_eq!(
        unsafe { drft_push(core::ptr::null_mut(), 5) }.faults,
        DRFT_FAULT_INVALID
    );
    // the heap path works and frees
    assert_eq!(
        unsafe { drft_create(bytes.as_ptr(), bytes.len(), &cfg, &mut ev) },
        0
    );
    assert_eq!(unsafe { drft_push(ev, 0) }.faults, 0);
    let mut tiny = [0u8; 8];
    let mut n = 0;
    assert_eq!(
        unsafe { drft_next_frame(ev, tiny.as_mut_ptr(), tiny.len(), &mut n) },
        core_code(Error::BufferTooSmall)
    );
    unsafe { drft_destroy(ev) };
    // every firmware_core error has its own code and text
    for (k, &e) in CORE_ERRORS.iter().enumerate() {
        assert_eq!(core_code(e), DRFT_ERR_CORE_BASE - k as i32);
        let t = unsafe { core::ffi::CStr::from_ptr(drft_error_text(core_code(e))) };
        assert!(e.to_string().starts_with(t.to_str().unwrap()), "{e:?}");
    }
}

/// Two components, a time base and heartbeats through the C ABI give the Rust evaluator's
/// frames byte for byte; an unknown azimuth is NAN.
#[test]
fn two_components_and_heartbeats_through_the_c_abi() {
    let bytes = table_bytes();
    let mut cfg = drft_default_config();
    cfg.mode = DRFT_MODE_GROUND;
    cfg.n_bridges = 2;
    cfg.bridge_freq_hz[..2].copy_from_slice(&[1.0, 2.0]);
    let table = Table::decode(&bytes).unwrap();
    let az = [35.0, f64::NAN];
    let mut rust = Evaluator::<N, 2>::new_two_axis(
        &config::<2>(&cfg, Mode::Ground),
        &table,
        &[Azimuth::Degrees(35.0), Azimuth::Unknown],
    )
    .unwrap();
    let mut ev: *mut DrftEvaluator = core::ptr::null_mut();
    let rc = unsafe { drft_create2(bytes.as_ptr(), bytes.len(), &cfg, az.as_ptr(), &mut ev) };
    assert_eq!(rc, 0);
    rust.set_heartbeat(50);
    rust.set_time_base(1_800_000_000_000_000);
    assert_eq!(unsafe { drft_set_heartbeat(ev, 50) }, 0);
    unsafe { drft_set_time_base(ev, 1_800_000_000_000_000) };
    let sig = signal();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut buf = [0u8; DRFT_MAX_FRAME];
    let mut n = 0usize;
    for (i, &s) in sig.iter().enumerate() {
        let s2 = sig[(i + 700) % sig.len()];
        let o = rust.push2(s, s2);
        let c = unsafe { drft_push2(ev, s, s2) };
        assert_eq!(c.faults, o.faults.0);
        while let Some(m) = rust.next_message() {
            let k = message::encode(&m, &mut buf).unwrap();
            a.extend_from_slice(&buf[..k]);
        }
        while unsafe { drft_next_frame(ev, buf.as_mut_ptr(), buf.len(), &mut n) } == 1 {
            b.extend_from_slice(&buf[..n]);
        }
    }
    assert_eq!(a, b);
    let beats = a.iter().filter(|&&x| x == 0).count();
    assert!(beats > 2 * sig.len() / 50, "{beats} frames");
    // a one-component push into it is a fault; NAN in the first slot is fine, ±inf is not
    let out = unsafe { drft_push(ev, 1) };
    assert!(out.faults & 64 != 0);
    unsafe { drft_destroy(ev) };
    let bad = [f64::INFINITY, 0.0];
    let mut ev: *mut DrftEvaluator = core::ptr::null_mut();
    let rc = unsafe { drft_create2(bytes.as_ptr(), bytes.len(), &cfg, bad.as_ptr(), &mut ev) };
    assert_eq!(rc, DRFT_ERR_CORE_BASE - 22);
    assert!(ev.is_null());
    assert!(unsafe { core::ffi::CStr::from_ptr(drft_error_text(rc)) }
        .to_str()
        .unwrap()
        .contains("azimuth"));
}
