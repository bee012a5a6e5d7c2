//! Latency and load of `generator device listen`: N stations of two channels at 200 sps streaming in
//! real time from a SeedLink server (seedlink-rs-server, in this process, 127.0.0.1), one
//! bridge per station, heartbeats every second, messages to a file.
//!
//! ```text
//! cargo test -p generator --no-run      # target/debug/generator at the test profile (opt 2)
//! cargo run -p generator --example listen_latency -- --generator target/debug/generator \
//!     --stations 1,10,100 --seconds 60
//! ```
//!
//! Each second every channel gets a record of the second just past (200 samples of noise,
//! one 512-byte Steim2 record), pushed when its last sample is due. The gateway measures, per
//! packet, the time from its arrival to the last of its messages handed to the outputs
//! (p50/p99 from its summary); its CPU time (utime + stime from /proc, before SIGTERM) over the
//! run gives the CPU per station.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

use clap::Parser;
use generator::records::mseed;
use seedlink_rs_server::{SeedLinkServer, ServerConfig};

#[derive(Parser)]
struct Args {
    /// The gateway binary.
    #[arg(long, default_value = "target/debug/generator")]
    generator: String,
    /// Station counts to run, comma-separated.
    #[arg(long, default_value = "1,10,100")]
    stations: String,
    /// Seconds of streaming per run.
    #[arg(long, default_value_t = 60)]
    seconds: u64,
}

const RATE: usize = 200;

/// CPU seconds (user + system) of process `pid`.
fn cpu_seconds(pid: u32) -> f64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    // fields after the parenthesised command name; utime and stime are fields 14 and 15
    let rest = s.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    let hz = Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .trim()
                .parse::<f64>()
                .ok()
        })
        .unwrap_or(100.0);
    (ticks(11) + ticks(12)) / hz
}

/// Reads the lines appended to the gateway's file.
#[derive(Default)]
struct Tail {
    offset: u64,
    partial: String,
}

impl Tail {
    /// Samples of the heartbeats appended since the last call.
    fn heartbeats(&mut self, p: &std::path::Path) -> Vec<u64> {
        use std::io::{Read, Seek, SeekFrom};
        let Ok(mut f) = std::fs::File::open(p) else {
            return Vec::new();
        };
        let mut buf = String::new();
        if f.seek(SeekFrom::Start(self.offset)).is_err() || f.read_to_string(&mut buf).is_err() {
            return Vec::new();
        }
        self.offset += buf.len() as u64;
        self.partial.push_str(&buf);
        let mut out = Vec::new();
        while let Some(i) = self.partial.find('\n') {
            let line: String = self.partial.drain(..=i).collect();
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) {
                if v["message"]["type"] == "heartbeat" {
                    out.extend(v["message"]["sample"].as_u64());
                }
            }
        }
        out
    }
}

fn noise(seed: u64, n: usize) -> Vec<i32> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 201) as i32 - 100
        })
        .collect()
}

fn run(generator: &str, n: usize, seconds: u64) {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let (server, store) = rt.block_on(async {
        let s = SeedLinkServer::bind_with_config(
            "127.0.0.1:0",
            ServerConfig {
                ring_capacity: 100_000,
                ..ServerConfig::default()
            },
        )
        .await
        .unwrap();
        let st = s.store().clone();
        (s, st)
    });
    let addr = server.local_addr().unwrap().to_string();
    let now_ns = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as i128;
    let t0_ns = now_ns / 1_000_000_000 * 1_000_000_000;
    let stations: Vec<String> = (0..n).map(|i| format!("S{i:03}")).collect();
    let push_second = |k: i64| {
        for (i, sta) in stations.iter().enumerate() {
            for (c, cha) in ["HN1", "HN2"].iter().enumerate() {
                let counts = noise((k as u64) << 20 | (i as u64) << 1 | c as u64, RATE);
                let start = t0_ns + i128::from(k) * 1_000_000_000;
                for r in
                    mseed::write_counts(&format!("XX.{sta}.00.{cha}"), start, RATE as f64, &counts)
                        .unwrap()
                {
                    store.push("XX", sta, &r).unwrap();
                }
            }
        }
    };
    // the first second is on the server before the gateway asks for its streams
    push_second(0);
    let out = std::env::temp_dir().join(format!("listen-latency-{}-{n}.jsonl", std::process::id()));
    let mut cmd = Command::new(generator);
    cmd.args(["listen", "--server", &addr]);
    for sta in &stations {
        cmd.args(["--stream", &format!("XX.{sta}.00.HN1,HN2@0,90")]);
    }
    cmd.args([
        "--bridge",
        "b1:2.9:30",
        "--mode",
        "ground",
        "--rate",
        "200",
        "--heartbeat-s",
        "1",
        "--out",
    ])
    .arg(&out)
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    let child = cmd.spawn().unwrap();
    let pid = child.id();
    let start = Instant::now();
    // end to end: push of second k -> its heartbeat (sample 200 k + 199) in the gateway's file,
    // seen by polling the file every millisecond
    let mut pushed: Vec<Option<Instant>> = vec![None; seconds as usize + 1];
    let mut e2e_ms: Vec<f64> = Vec::new();
    let mut tail = Tail::default();
    rt.block_on(async {
        tokio::spawn(server.run());
        for k in 1..=seconds as i64 + 1 {
            // the record of second k is complete at t0 + k + 1 s
            let due = Duration::from_secs((k + 1) as u64)
                .saturating_sub(Duration::from_nanos((now_ns - t0_ns) as u64));
            while start.elapsed() < due {
                for hb in tail.heartbeats(&out) {
                    let sec = (hb + 1) / RATE as u64;
                    if let Some(Some(t)) = sec.checked_sub(1).and_then(|s| pushed.get(s as usize)) {
                        e2e_ms.push(t.elapsed().as_secs_f64() * 1e3);
                    }
                }
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
            if k <= seconds as i64 {
                push_second(k);
                pushed[k as usize] = Some(Instant::now());
            }
        }
    });
    e2e_ms.sort_by(f64::total_cmp);
    let q = |p: f64| {
        e2e_ms
            .get(((p * e2e_ms.len() as f64).ceil() as usize).clamp(1, e2e_ms.len().max(1)) - 1)
            .copied()
            .unwrap_or(f64::NAN)
    };
    let e2e = format!(
        "  push to the server -> heartbeat in the gateway's file (1 ms polling): p50 {:.1} ms, p99 {:.1} ms ({} of {} heartbeats)",
        q(0.5),
        q(0.99),
        e2e_ms.len(),
        n as u64 * seconds
    );
    let wall = start.elapsed().as_secs_f64();
    let cpu = cpu_seconds(pid);
    Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let lat = err
        .lines()
        .find(|l| l.contains("packet arrival to publication"))
        .unwrap_or("no latency line");
    let summary = err
        .lines()
        .find(|l| l.contains("packets ("))
        .unwrap_or("no summary");
    println!(
        "{n} stations x 2 channels at {RATE} sps, {seconds} s: gateway CPU {cpu:.2} s over {wall:.1} s \
         = {:.3} % of a core per station; {}",
        100.0 * cpu / wall / n as f64,
        lat.trim_start_matches("listen: ")
    );
    println!("{e2e}");
    println!("  {}", summary.trim_start_matches("listen: "));
    let _ = std::fs::remove_file(&out);
}

fn main() {
    let a = Args::parse();
    for n in a.stations.split(',') {
        let n: usize = n
            .trim()
            .parse()
            .expect("--stations: comma-separated counts");
        run(&a.generator, n, a.seconds);
    }
}
