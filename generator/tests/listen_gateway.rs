//! `generator device listen` against a real SeedLink server (seedlink-rs-server, in this process, on
//! 127.0.0.1): a FEMA pair as miniSEED counts gives the messages of `generator device replay` line
//! for line, through a server shut down mid-stream and started again on its journal; an
//! unknown stream is refused; an unreachable server is retried with a growing backoff.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use generator::records::mseed;
use seedlink_rs_server::{DataStore, SeedLinkServer, ServerConfig, ShutdownHandle, SyncPolicy};

const START: &str = "2027-01-15T08:00:00Z";
const START_NS: i128 = 1_800_000_000_000_000_000;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("listen-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A SeedLink server on its own thread and runtime.
struct Server {
    addr: String,
    store: DataStore,
    stop: ShutdownHandle,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Server {
    fn start(addr: &str, journal: &Path) -> Server {
        let (tx, rx) = std::sync::mpsc::channel();
        let addr = addr.to_string();
        let journal = journal.to_path_buf();
        let thread = std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .unwrap();
            rt.block_on(async move {
                let cfg = ServerConfig {
                    persist_dir: Some(journal),
                    sync_policy: SyncPolicy::EveryRecord,
                    ..ServerConfig::default()
                };
                let s = SeedLinkServer::bind_with_config(&addr, cfg).await.unwrap();
                let a = s.local_addr().unwrap().to_string();
                tx.send((a, s.store().clone(), s.shutdown_handle()))
                    .unwrap();
                s.run().await;
            });
        });
        let (addr, store, stop) = rx.recv().unwrap();
        Server {
            addr,
            store,
            stop,
            thread: Some(thread),
        }
    }

    fn push(&self, records: &[(String, Vec<u8>)]) {
        for (sta, b) in records {
            self.store.push("XX", sta, b).unwrap();
        }
    }

    fn stop(mut self) {
        self.stop.shutdown();
        if let Some(t) = self.thread.take() {
            t.join().unwrap();
        }
    }
}

/// Records of the two channels in the order their last sample is taken.
fn station_records(sta: &str, c1: &[i32], c2: &[i32], rate: f64) -> Vec<(String, Vec<u8>)> {
    let mut all = Vec::new();
    for (cha, c) in [("HN1", c1), ("HN2", c2)] {
        let mut at = 0usize;
        for r in mseed::write_counts(&format!("XX.{sta}.00.{cha}"), START_NS, rate, c).unwrap() {
            let n = mseed::counts_record(&r).unwrap().unwrap().counts.len();
            at += n;
            all.push((at, sta.to_string(), r));
        }
    }
    all.sort_by_key(|(end, _, _)| *end);
    all.into_iter().map(|(_, s, r)| (s, r)).collect()
}

fn listen(args: &[&str], out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_generator"))
        .args(["device", "listen"])
        .args(args)
        .arg("--messages")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn lines(p: &Path) -> usize {
    std::fs::read_to_string(p).map_or(0, |s| s.lines().count())
}

/// Waits until `p` holds `n` lines (a guard of 120 s against a hang, not a measurement).
fn wait_lines(p: &Path, n: usize) {
    let t = Instant::now();
    while lines(p) < n {
        assert!(
            t.elapsed() < Duration::from_secs(120),
            "{} holds {} lines, {n} expected",
            p.display(),
            lines(p)
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// SIGTERM, then the exit status and stderr.
fn stop(child: Child) -> (bool, String) {
    let pid = child.id().to_string();
    Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_fema_pair_over_seedlink_gives_the_messages_of_replay_through_a_server_restart() {
    let Some(shared) = common::shared_dir("the FEMA records") else {
        return;
    };
    let rec = shared.join("records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2");
    let rec = rec.to_str().unwrap();
    let d = tmp("pair");
    let counts = d.join("counts.txt");
    let replay_args = [
        "--second-component",
        "pair",
        "--azimuth",
        "30",
        "--mode",
        "ground",
        "--bridge-freq",
        "2.9",
        "--pga",
        "8",
        "--rate",
        "100",
        "--heartbeat",
        "1",
    ];
    let mut args = vec!["device", "replay", rec];
    args.extend(replay_args);
    args.extend(["--start-utc", START, "--json", "--counts"]);
    args.push(counts.to_str().unwrap());
    let (ok, want, err) = common::generator(&args);
    assert!(ok, "{err}");
    let want: Vec<serde_json::Value> = want
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(
        want.iter()
            .any(|m| m["type"] == "alarm" && m["level"] == "stop"),
        "the record at 8 m/s2 reaches the stop level"
    );
    let (mut c1, mut c2) = (Vec::new(), Vec::new());
    for l in std::fs::read_to_string(&counts).unwrap().lines() {
        let (a, b) = l.split_once(',').unwrap();
        c1.push(a.parse().unwrap());
        c2.push(b.parse().unwrap());
    }
    let records = station_records("BR01", &c1, &c2, 100.0);
    assert!(records.len() > 10, "{} records", records.len());
    let half = records.len() / 2;

    let journal = d.join("journal");
    let server = Server::start("127.0.0.1:0", &journal);
    let addr = server.addr.clone();
    server.push(&records[..half]);
    let out = d.join("listen.jsonl");
    let child = listen(
        &[
            "--server",
            &addr,
            "--stream",
            "XX.BR01.00.HN1,HN2@0,90",
            "--bridge",
            "b1:2.9:30",
            "--mode",
            "ground",
            "--rate",
            "100",
            "--heartbeat",
            "1",
        ],
        &out,
    );
    // the first heartbeat is out: the gateway streams; then the server goes down
    wait_lines(&out, 3);
    server.stop();
    let server = Server::start(&addr, &journal);
    server.push(&records[half..]);
    wait_lines(&out, want.len());
    let (ok, err) = stop(child);
    server.stop();
    assert!(ok, "{err}");
    assert!(err.contains("reconnected to"), "{err}");
    assert!(err.contains("0 gap samples"), "no sample lost: {err}");
    let got: Vec<serde_json::Value> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(got
        .iter()
        .all(|g| g["station"] == "XX.BR01" && g["bridge"] == "b1"));
    let got: Vec<&serde_json::Value> = got.iter().map(|g| &g["message"]).collect();
    assert_eq!(got.len(), want.len());
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(*g, w, "message {k}");
    }
}

/// Samples of quiet noise, counts.
fn noise(n: usize, seed: usize) -> Vec<i32> {
    (0..n)
        .map(|i| generator::products::replay::tail_noise(i + seed))
        .collect()
}

#[test]
fn a_stream_the_server_does_not_carry_is_refused() {
    let d = tmp("unknown");
    let server = Server::start("127.0.0.1:0", &d.join("journal"));
    server.push(&station_records(
        "BR01",
        &noise(500, 0),
        &noise(500, 99),
        100.0,
    ));
    let out = d.join("out.jsonl");
    let child = listen(
        &[
            "--server",
            &server.addr,
            "--stream",
            "XX.BR02.00.HN1,HN2@0,90",
            "--bridge",
            "b1:2.9:30",
            "--rate",
            "100",
        ],
        &out,
    );
    let o = child.wait_with_output().unwrap();
    server.stop();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("carries no stream XX.BR02.00.HN1")
            && err.contains("XX.BR01.00.HN1, XX.BR01.00.HN2"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn an_unreachable_server_is_retried_with_a_growing_backoff() {
    // a port nothing listens on: bound, then released
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let d = tmp("unreachable");
    let o = Command::new(env!("CARGO_BIN_EXE_generator"))
        .args([
            "device",
            "listen",
            "--server",
            &format!("127.0.0.1:{port}"),
            "--stream",
            "XX.BR01.00.HNE",
            "--bridge",
            "b1:2.9",
            "--rate",
            "100",
            "--run-for",
            "3",
            "--messages",
        ])
        .arg(d.join("out.jsonl"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("retrying in 0.5 s"), "{err}");
    assert!(
        err.contains("retrying in 1.0 s"),
        "the backoff doubles: {err}"
    );
    assert!(err.contains("0 packets"), "{err}");
}

#[test]
fn messages_an_unreachable_broker_never_acknowledges_are_counted_and_exit_1() {
    let d = tmp("nobroker");
    let server = Server::start("127.0.0.1:0", &d.join("journal"));
    server.push(&station_records(
        "BR01",
        &noise(400, 0),
        &noise(400, 99),
        100.0,
    ));
    let closed = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let out = d.join("out.jsonl");
    let child = listen(
        &[
            "--server",
            &server.addr,
            "--stream",
            "XX.BR01.00.HN1,HN2@0,90",
            "--bridge",
            "b1:2.9:30",
            "--rate",
            "100",
            "--heartbeat",
            "1",
            "--mqtt",
            &format!("127.0.0.1:{closed}"),
        ],
        &out,
    );
    // 400 samples: time bases and heartbeats at samples 99, 199, 299, 399
    wait_lines(&out, 9);
    let (ok, err) = stop(child);
    server.stop();
    assert!(!ok, "{err}");
    let n = lines(&out);
    assert!(
        err.contains(&format!("MQTT {n} queued, 0 acknowledged")),
        "{n} lines: {err}"
    );
    assert!(
        err.contains(&format!("{n} messages were not published")),
        "{err}"
    );
}

#[test]
fn bad_stream_and_bridge_specifications_are_refused_with_the_option() {
    let base = [
        "device",
        "listen",
        "--server",
        "127.0.0.1:18000",
        "--rate",
        "100",
        "--messages",
        "/dev/null",
    ];
    for (extra, needle) in [
        (
            vec!["--stream", "XX.BR01.00.HN1,HN2", "--bridge", "b1:2.9:30"],
            "not in their names",
        ),
        (
            vec!["--stream", "XX.BR01.00.HNN,HNE", "--bridge", "b1:2.9"],
            "need the bridge's azimuth",
        ),
        (
            vec!["--stream", "XX.BR01.00.HNE", "--bridge", "b1:2.9:30"],
            "an azimuth needs streams of two channels",
        ),
        (
            vec!["--stream", "XX.BR*.00.HNE", "--bridge", "b1:2.9"],
            "no wildcards",
        ),
        (
            vec!["--stream", "XX.BR01.00.HNE", "--bridge", "b/1:2.9"],
            "--bridge = 'b/1:2.9'",
        ),
        (
            vec!["--stream", "XX.BR01.00.HNE", "--bridge", "b1:9"],
            "--bridge = 'b1:9': evaluator configuration refused by firmware_core: bridge frequency",
        ),
        (
            vec![
                "--stream",
                "XX.BR01.00.HNN,HNE",
                "--bridge",
                "b1:2.9:unknown",
                "--mode",
                "deck",
            ],
            "deck mode",
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(&extra);
        let (ok, _, err) = common::generator(&args);
        assert!(!ok, "{extra:?} accepted");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// The samples of each station's summary line: (evaluated, gap, repeated).
fn station_summary(err: &str, key: &str) -> (u64, u64, u64) {
    let line = err
        .lines()
        .find(|l| l.starts_with(&format!("listen: {key}: ")))
        .unwrap_or_else(|| panic!("no summary of {key}: {err}"));
    let num = |after: &str| -> u64 {
        line.split(after)
            .next()
            .unwrap()
            .rsplit(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    (
        num(" samples evaluated"),
        num(" gap samples"),
        num(" repeated samples dropped"),
    )
}

/// Whether `out` holds a heartbeat of `station` at sample `at` or later.
fn heartbeat_at(out: &Path, station: &str, at: u64) -> bool {
    std::fs::read_to_string(out).is_ok_and(|s| {
        s.lines().any(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["station"] == station
                && v["message"]["type"] == "heartbeat"
                && v["message"]["sample"].as_u64().is_some_and(|s| s >= at)
        })
    })
}

fn wait_heartbeat(out: &Path, station: &str, at: u64) {
    let t = Instant::now();
    while !heartbeat_at(out, station, at) {
        assert!(
            t.elapsed() < Duration::from_secs(120),
            "no heartbeat of {station} at sample {at} in {}",
            out.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn two_stations_resume_over_a_server_restart_without_a_lost_or_repeated_sample() {
    // seedlink-rs-server keeps one resume point per connection, the last DATA it was sent:
    // BR02 (listed last) falls silent while BR01 goes on, so BR02's last packet is older
    // than BR01's when the server goes down
    let n = 6000;
    let a = station_records("BR01", &noise(n, 0), &noise(n, 7), 100.0);
    let b = station_records("BR02", &noise(n, 3), &noise(n, 11), 100.0);
    let (a1, a2) = a.split_at(a.len() / 2);
    let (b1, b2) = b.split_at(b.len() / 2);
    assert!(
        a1.len() >= 2 && b1.len() >= 2,
        "{} and {} records",
        a.len(),
        b.len()
    );
    let d = tmp("stations");
    let journal = d.join("journal");
    let server = Server::start("127.0.0.1:0", &journal);
    let addr = server.addr.clone();
    server.push(b1);
    server.push(a1);
    let out = d.join("listen.jsonl");
    let child = listen(
        &[
            "--server",
            &addr,
            "--stream",
            "XX.BR01.00.HN1,HN2@0,90",
            "--stream",
            "XX.BR02.00.HN1,HN2@0,90",
            "--bridge",
            "b1:2.9:30",
            "--rate",
            "100",
            "--heartbeat",
            "1",
        ],
        &out,
    );
    // BR01's records after BR02's last have reached the gateway
    wait_heartbeat(&out, "XX.BR01", 99);
    server.stop();
    let server = Server::start(&addr, &journal);
    server.push(b2);
    server.push(a2);
    let last = n as u64 - 1;
    wait_heartbeat(&out, "XX.BR01", last);
    wait_heartbeat(&out, "XX.BR02", last);
    let (ok, err) = stop(child);
    server.stop();
    assert!(ok, "{err}");
    assert!(err.contains("reconnected to"), "{err}");
    for key in ["XX.BR01", "XX.BR02"] {
        assert_eq!(
            station_summary(&err, key),
            (n as u64, 0, 0),
            "{key}: every sample once, none lost, none repeated: {err}"
        );
    }
}
