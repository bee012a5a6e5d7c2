//! The SeedLink connection: subscribe, read packets, reconnect with backoff and resume at the
//! last sequence number of each station.

use std::collections::HashMap;
use std::future::Future;
use std::time::{Duration, Instant};

use seedlink_rs_client::{ClientConfig, ClientError, OwnedFrame, SeedLinkClient};
use seedlink_rs_protocol::{InfoLevel, SequenceNumber};

use super::publish::Sinks;
use super::station::{Outgoing, Station};
use super::{ListenConfig, ListenError, StreamSpec, Summary};
use crate::records::mseed;

/// Most latencies kept for the summary.
const MAX_LATENCIES: usize = 1_000_000;

/// The value of attribute `name` in the tag text `tag` (`name="value"`).
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let a = tag.find(&key)? + key.len();
    let b = tag[a..].find('"')?;
    Some(&tag[a..a + b])
}

/// The streams an `INFO STREAMS` document lists, `NET.STA.LOC.CHA`.
pub(super) fn listed_streams(xml: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut station: Option<(String, String)> = None;
    for tag in xml.split('<').skip(1) {
        let tag = tag.split('>').next().unwrap_or("");
        if tag.starts_with("station ") {
            station = match (attribute(tag, "network"), attribute(tag, "name")) {
                (Some(n), Some(s)) => Some((n.to_string(), s.to_string())),
                _ => None,
            };
        } else if tag.starts_with("stream ") {
            if let (Some((n, s)), Some(c)) = (&station, attribute(tag, "seedname")) {
                let loc = attribute(tag, "location").unwrap_or("");
                out.push(format!("{n}.{s}.{}.{c}", loc.trim()));
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

/// Where each station resumes: the sequence number of its last packet and that packet's
/// place in the arrival order of this gateway.
type Resume = HashMap<String, (SequenceNumber, u64)>;

/// Connects, checks the streams (first connection), subscribes each station (resuming at
/// its sequence number) and starts the stream.
///
/// The stations are subscribed in the order their last packets arrived, the most recent
/// last. A server that keeps one resume point per connection (the last `DATA` it was
/// sent, as seedlink-rs-server does) then resumes after the last packet received: one
/// connection delivers in sequence order, so no station has a packet before that point it
/// did not receive, and none receives one again. A server that keeps one per station (as
/// the protocol has it) is not affected by the order.
async fn open(
    cfg: &ListenConfig,
    streams: &[StreamSpec],
    resume: &Resume,
    check: bool,
) -> Result<SeedLinkClient, Result<ClientError, ListenError>> {
    let ccfg = ClientConfig {
        connect_timeout: Duration::from_secs(10),
        read_timeout: cfg.read_timeout,
        prefer_v4: true,
    };
    let mut c = SeedLinkClient::connect_with_config(&cfg.server, ccfg)
        .await
        .map_err(Ok)?;
    if check {
        let frames = c.info(InfoLevel::Streams).await.map_err(Ok)?;
        let xml: String = frames
            .iter()
            .map(|f| String::from_utf8_lossy(f.payload()).replace('\0', ""))
            .collect();
        let listed = listed_streams(&xml);
        for s in streams {
            for i in 0..s.channels.len() {
                let id = s.channel_id(i);
                if !listed.contains(&id) {
                    return Err(Err(ListenError::UnknownStream {
                        server: cfg.server.clone(),
                        stream: id,
                        available: if listed.is_empty() {
                            "nothing".into()
                        } else {
                            listed.join(", ")
                        },
                    }));
                }
            }
        }
    }
    let mut order: Vec<&StreamSpec> = streams.iter().collect();
    order.sort_by_key(|s| resume.get(&s.key()).map(|&(_, at)| at));
    for s in order {
        let refused = |e: ClientError| match e {
            ClientError::ServerError(reason) => Err(ListenError::Refused {
                server: cfg.server.clone(),
                station: s.key(),
                reason,
            }),
            other => Ok(other),
        };
        c.station(&s.station, &s.network).await.map_err(refused)?;
        for ch in &s.channels {
            let pattern = format!("{}{ch}.D", s.location);
            c.select(&pattern).await.map_err(refused)?;
        }
        match resume.get(&s.key()) {
            Some(&(seq, _)) => c.data_from(seq).await.map_err(refused)?,
            None => c.data().await.map_err(refused)?,
        }
    }
    c.end_stream().await.map_err(Ok)?;
    Ok(c)
}

/// What one packet did.
enum Handled {
    /// Messages (possibly none) from a record with samples.
    Messages,
    /// A record without samples.
    Empty,
    /// Refused (reported).
    Refused,
}

fn handle(
    frame: &OwnedFrame,
    stations: &mut [Station],
    index: &HashMap<String, usize>,
    out: &mut Vec<Outgoing>,
) -> Handled {
    let seq = frame.sequence().value();
    let rec = match mseed::counts_record(frame.payload()) {
        Ok(Some(r)) => r,
        Ok(None) => return Handled::Empty,
        Err(e) => {
            eprintln!("listen: packet {seq}: miniSEED record refused: {e}");
            return Handled::Refused;
        }
    };
    let key = rec.id.rsplitn(3, '.').nth(2).unwrap_or("").to_string();
    let Some(&i) = index.get(&key) else {
        eprintln!(
            "listen: packet {seq}: {} is not a configured stream, refused",
            rec.id
        );
        return Handled::Refused;
    };
    match stations[i].accept(&rec, out) {
        Ok(a) => {
            if a.overlap > 0 {
                eprintln!(
                    "listen: packet {seq}: {} samples of {} already received, dropped",
                    a.overlap, rec.id
                );
            }
            Handled::Messages
        }
        Err(e) => {
            eprintln!("listen: packet {seq}: {e}, refused");
            Handled::Refused
        }
    }
}

/// The gateway's main loop (module docs of `listen`).
pub(super) async fn serve(
    cfg: ListenConfig,
    mut stations: Vec<Station>,
) -> Result<Summary, ListenError> {
    let mut sinks = Sinks::open(&cfg.sinks)?;
    let stop = stop_signal(cfg.run_for)?;
    tokio::pin!(stop);
    let index: HashMap<String, usize> = stations
        .iter()
        .enumerate()
        .map(|(i, s)| (s.key(), i))
        .collect();
    let streams: Vec<StreamSpec> = stations.iter().map(|s| s.spec().clone()).collect();
    let mut summary = Summary::default();
    let mut resume = Resume::new();
    let (initial, max) = cfg.backoff;
    let mut backoff = initial;
    let mut connections = 0u64;
    let mut out = Vec::new();
    let result = 'outer: loop {
        let opened = tokio::select! {
            r = open(&cfg, &streams, &resume, cfg.check_streams && connections == 0) => r,
            _ = &mut stop => break 'outer Ok(()),
        };
        let mut client = match opened {
            Ok(c) => c,
            Err(Err(fatal)) => break 'outer Err(fatal),
            Err(Ok(e)) => {
                eprintln!(
                    "listen: SeedLink server {}: {e}; retrying in {:.1} s",
                    cfg.server,
                    backoff.as_secs_f64()
                );
                tokio::select! {
                    _ = tokio::time::sleep(backoff) => {},
                    _ = &mut stop => break 'outer Ok(()),
                }
                backoff = (backoff * 2).min(max);
                continue;
            }
        };
        connections += 1;
        if connections > 1 {
            let at: Vec<String> = streams
                .iter()
                .map(|s| match resume.get(&s.key()) {
                    Some((q, _)) => format!("{} after packet {}", s.key(), q.value()),
                    None => format!("{} from the start", s.key()),
                })
                .collect();
            eprintln!(
                "listen: reconnected to {}, resuming {}",
                cfg.server,
                at.join(", ")
            );
        } else {
            eprintln!("listen: connected to {}", cfg.server);
        }
        loop {
            let frame = tokio::select! {
                f = client.next_frame() => f,
                _ = &mut stop => break 'outer Ok(()),
            };
            let frame = match frame {
                Ok(Some(f)) => f,
                Ok(None) => {
                    eprintln!(
                        "listen: SeedLink server {} closed the connection; reconnecting",
                        cfg.server
                    );
                    break;
                }
                Err(e) => {
                    eprintln!(
                        "listen: SeedLink connection to {} lost: {e}; reconnecting",
                        cfg.server
                    );
                    break;
                }
            };
            let arrival = Instant::now();
            backoff = initial;
            summary.packets += 1;
            out.clear();
            if let Some(k) = frame.station_key() {
                resume.insert(
                    format!("{}.{}", k.network, k.station),
                    (frame.sequence(), summary.packets),
                );
            }
            match handle(&frame, &mut stations, &index, &mut out) {
                Handled::Messages => {
                    sinks.publish(&out);
                    if summary.latency_us.len() < MAX_LATENCIES {
                        let us = arrival.elapsed().as_micros();
                        summary
                            .latency_us
                            .push(u32::try_from(us).unwrap_or(u32::MAX));
                    }
                }
                Handled::Empty => {}
                Handled::Refused => summary.packets_refused += 1,
            }
        }
        tokio::select! {
            _ = tokio::time::sleep(backoff) => {},
            _ = &mut stop => break 'outer Ok(()),
        }
        backoff = (backoff * 2).min(max);
    };
    summary.reconnects = connections.saturating_sub(1);
    summary.publish = sinks.finish(Duration::from_secs(5)).await;
    summary.evaluator_dropped = stations.iter().map(|s| s.dropped_messages()).sum();
    summary.stations = stations.iter().map(|s| (s.key(), s.stats())).collect();
    result.map(|()| summary)
}

/// Resolves at SIGINT, SIGTERM or after `run_for`.
fn stop_signal(run_for: Option<Duration>) -> Result<impl Future<Output = ()>, ListenError> {
    use tokio::signal::unix::{signal, SignalKind};
    let mut term = signal(SignalKind::terminate()).map_err(ListenError::Runtime)?;
    let mut int = signal(SignalKind::interrupt()).map_err(ListenError::Runtime)?;
    Ok(async move {
        let timer = async {
            match run_for {
                Some(d) => tokio::time::sleep(d).await,
                None => std::future::pending().await,
            }
        };
        tokio::select! {
            _ = term.recv() => {},
            _ = int.recv() => {},
            _ = timer => {},
        }
    })
}
