//! A station and its SeedLink server for the gateway's end-to-end test (`.ci/e2e-station.sh`).
//!
//! ```text
//! seedlink_feed write COUNTS --id NET.STA.LOC.CH1[,CH2] --rate HZ --start-utc T --out F.mseed
//!     counts (one integer, or `c1,c2`, per line: `generator device replay --counts`) as 512-byte
//!     miniSEED 2 Steim2 records, as many samples per record as fit
//! seedlink_feed serve F.mseed... --port P --journal DIR [--speed X] [--skip-record K]
//!     a SeedLink server (seedlink-rs-server) on 127.0.0.1:P, journaled in DIR, that receives
//!     the records in the order their last sample was taken, at X times real time; the number
//!     pushed is kept in DIR/pushed, so a server killed and started again carries on where it
//!     stopped (with the sequence numbers its journal recovers), as a station's own buffer
//!     would; a record the journal holds is never pushed again, even when the server was
//!     killed between the push and the count. --skip-record K never pushes record K (a
//!     record lost before the server).
//! ```
//!
//! Prints `ready` once every channel has a record on the server and `done` after the last.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use generator::records::mseed;
use seedlink_rs_server::{LocalConnector, SeedLinkServer, ServerConfig, SyncPolicy};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Counts to miniSEED.
    Write {
        counts: PathBuf,
        #[arg(long)]
        id: String,
        #[arg(long)]
        rate: f64,
        #[arg(long)]
        start_utc: String,
        #[arg(long)]
        out: PathBuf,
    },
    /// miniSEED records to a SeedLink server.
    Serve {
        files: Vec<PathBuf>,
        #[arg(long)]
        port: u16,
        #[arg(long)]
        journal: PathBuf,
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
        #[arg(long)]
        skip_record: Option<usize>,
    },
}

fn fail(msg: String) -> ! {
    eprintln!("seedlink_feed: {msg}");
    std::process::exit(1)
}

fn write(counts: &Path, id: &str, rate: f64, start: &str, out: &Path) {
    let text = std::fs::read_to_string(counts)
        .unwrap_or_else(|e| fail(format!("{}: {e}", counts.display())));
    let start_us = generator::products::decode::parse_utc(start)
        .unwrap_or_else(|| fail(format!("--start-utc {start}: not a UTC time")));
    let parts: Vec<&str> = id.split('.').collect();
    let [net, sta, loc, chans] = parts[..] else {
        fail(format!("--id {id}: NET.STA.LOC.CH1[,CH2]"))
    };
    let chans: Vec<&str> = chans.split(',').collect();
    let mut cols: Vec<Vec<i32>> = vec![Vec::new(); chans.len()];
    for (k, line) in text.lines().enumerate() {
        let v: Vec<i32> = line
            .split(',')
            .map(|x| x.trim().parse())
            .collect::<Result<_, _>>()
            .unwrap_or_else(|e| fail(format!("{}:{}: {e}", counts.display(), k + 1)));
        if v.len() != chans.len() {
            fail(format!(
                "{}:{}: {} values for {} channels",
                counts.display(),
                k + 1,
                v.len(),
                chans.len()
            ));
        }
        for (c, x) in cols.iter_mut().zip(v) {
            c.push(x);
        }
    }
    let mut bytes = Vec::new();
    for (ch, c) in chans.iter().zip(&cols) {
        let recs = mseed::write_counts(
            &format!("{net}.{sta}.{loc}.{ch}"),
            i128::from(start_us) * 1000,
            rate,
            c,
        )
        .unwrap_or_else(|e| fail(e));
        bytes.extend(recs.concat());
    }
    std::fs::write(out, bytes).unwrap_or_else(|e| fail(format!("{}: {e}", out.display())));
}

struct Rec {
    net: String,
    sta: String,
    channel: String,
    start_ns: i128,
    end_ns: i128,
    bytes: Vec<u8>,
}

fn records(files: &[PathBuf]) -> Vec<Rec> {
    let mut out = Vec::new();
    for f in files {
        let b = std::fs::read(f).unwrap_or_else(|e| fail(format!("{}: {e}", f.display())));
        for (k, chunk) in b.chunks(512).enumerate() {
            let r = mseed::counts_record(chunk)
                .unwrap_or_else(|e| fail(format!("{} record {k}: {e}", f.display())))
                .unwrap_or_else(|| fail(format!("{} record {k}: no samples", f.display())));
            let parts: Vec<&str> = r.id.split('.').collect();
            out.push(Rec {
                net: parts[0].to_string(),
                sta: parts[1].to_string(),
                channel: r.id.clone(),
                start_ns: r.start_ns,
                end_ns: r.start_ns + (r.counts.len() as f64 * 1e9 / r.rate_hz).round() as i128,
                bytes: chunk.to_vec(),
            });
        }
    }
    // a record is complete when its last sample is taken; ties in file order
    out.sort_by_key(|r| r.end_ns);
    out
}

/// The payloads the server holds (recovered from its journal): an in-process SeedLink 3
/// FETCH of every station, which the server answers with its whole ring and then closes.
async fn held(conn: &LocalConnector, stations: &[(&str, &str)]) -> Vec<Vec<u8>> {
    let mut io = conn.connect();
    let mut cmds = String::new();
    for (net, sta) in stations {
        cmds += &format!("STATION {sta} {net}\r\n");
    }
    cmds += "FETCH\r\n";
    let mut buf = Vec::new();
    if let Err(e) = async {
        io.write_all(cmds.as_bytes()).await?;
        io.read_to_end(&mut buf).await
    }
    .await
    {
        fail(format!("reading the recovered records: {e}"));
    }
    let mut body = &buf[..];
    for _ in stations {
        body = body
            .strip_prefix(b"OK\r\n")
            .unwrap_or_else(|| fail("the server refused a station of the recovery".into()));
    }
    if body.len() % 520 != 0 {
        fail(format!(
            "recovery: {} bytes are no whole SeedLink 3 frames",
            body.len()
        ));
    }
    body.chunks(520).map(|f| f[8..].to_vec()).collect()
}

async fn serve(files: &[PathBuf], port: u16, journal: &Path, speed: f64, skip: Option<usize>) {
    let recs = records(files);
    std::fs::create_dir_all(journal)
        .unwrap_or_else(|e| fail(format!("{}: {e}", journal.display())));
    let progress = journal.join("pushed");
    let pushed: usize = std::fs::read_to_string(&progress)
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(0);
    let config = ServerConfig {
        persist_dir: Some(journal.join("ring")),
        sync_policy: SyncPolicy::EveryRecord,
        ..ServerConfig::default()
    };
    let server = SeedLinkServer::bind_with_config(&format!("127.0.0.1:{port}"), config)
        .await
        .unwrap_or_else(|e| fail(format!("cannot serve on port {port}: {e}")));
    let store = server.store().clone();
    let conn = server.local_connector();
    tokio::spawn(server.run());
    // a record pushed (and journaled) just before a kill may miss its count in `pushed`
    let mut stations: Vec<(&str, &str)> = recs
        .iter()
        .map(|r| (r.net.as_str(), r.sta.as_str()))
        .collect();
    stations.sort();
    stations.dedup();
    let recovered = held(&conn, &stations).await;
    let pushed = recs
        .iter()
        .rposition(|r| recovered.contains(&r.bytes))
        .map_or(pushed, |k| pushed.max(k + 1));
    if !recovered.is_empty() {
        eprintln!(
            "seedlink_feed: {} records recovered from the journal, carrying on at record {pushed}",
            recovered.len()
        );
    }
    let mut channels: Vec<&str> = recs.iter().map(|r| r.channel.as_str()).collect();
    channels.sort();
    channels.dedup();
    let mut seen: Vec<&str> = recs[..pushed.min(recs.len())]
        .iter()
        .map(|r| r.channel.as_str())
        .collect();
    let mut ready = false;
    let t0 = Instant::now();
    let e0 = recs.get(pushed).map_or(0, |r| r.end_ns);
    for (k, r) in recs.iter().enumerate().skip(pushed) {
        let due = Duration::from_secs_f64(((r.end_ns - e0) as f64 / 1e9 / speed).max(0.0));
        if let Some(wait) = due.checked_sub(t0.elapsed()) {
            tokio::time::sleep(wait).await;
        }
        if skip == Some(k) {
            println!(
                "skipped {} {}",
                r.channel,
                generator::products::decode::utc_string(r.start_ns.div_euclid(1000))
            );
        } else {
            store
                .push(&r.net, &r.sta, &r.bytes)
                .unwrap_or_else(|e| fail(format!("push of record {k}: {e}")));
            seen.push(&r.channel);
        }
        std::fs::write(&progress, format!("{}\n", k + 1))
            .unwrap_or_else(|e| fail(format!("{}: {e}", progress.display())));
        if !ready && channels.iter().all(|c| seen.contains(c)) {
            ready = true;
            println!("ready");
        }
    }
    if !ready {
        println!("ready");
    }
    println!("done");
    std::future::pending::<()>().await;
}

fn main() {
    match Cli::parse().cmd {
        Cmd::Write {
            counts,
            id,
            rate,
            start_utc,
            out,
        } => write(&counts, &id, rate, &start_utc, &out),
        Cmd::Serve {
            files,
            port,
            journal,
            speed,
            skip_record,
        } => {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .unwrap_or_else(|e| fail(format!("runtime: {e}")));
            rt.block_on(serve(&files, port, &journal, speed, skip_record));
        }
    }
}
