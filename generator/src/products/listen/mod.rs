//! The SeedLink gateway behind `generator device listen`: live miniSEED from a SeedLink server through
//! one firmware_core evaluator per station and configured bridge, every message published.
//!
//! ```text
//! SeedLink server --(STATION/SELECT/DATA [seq], END)--> client (seedlink-rs-client)
//!   -> miniSEED record checked and decoded (records::mseed::counts_record), integer counts
//!   -> station: the channels aligned by start time at --rate; a gap -> Evaluator::report_gap
//!   -> one evaluator per bridge (replay::device_evaluator, as `generator device replay` builds it),
//!      its time base the first record's start
//!   -> every message as a JSON line (the object `generator device replay --json` prints, with the
//!      station and the bridge) to stdout and/or a file, to MQTT (QoS 1, one topic per
//!      station and bridge) and, for an alarm, a CAP 1.2 alert
//! ```
//!
//! **Liveness**: the evaluators count samples, not wall time; a heartbeat round comes every
//! `--heartbeat-s` of data. A station that stops sending, a gateway that stops, a broker that
//! stops forwarding all give the same sign to a receiver: no heartbeat. The rule is the
//! device's: no heartbeat within two periods is a fault, never "safe".
//!
//! **Connection**: a dropped connection is re-opened with backoff (reported on stderr) and
//! resumes each station at the last sequence number received (`DATA seq`; the stations in
//! the order their last packets arrived, for a server with one resume point per connection);
//! the samples a server sends again are dropped by index, those it lost leave a gap, which
//! the evaluators see as the `GAP` fault. An unreachable server is retried with the same backoff. Before the
//! first subscription the server's stream list (`INFO STREAMS`) must hold every configured
//! channel: an unknown stream is refused, it would only ever be silence.
//!
//! **Publication**: a message that cannot be written or queued is counted and reported at
//! once; MQTT messages count as published when the broker acknowledges them (PUBACK); the
//! summary at exit gives every count and the exit code is 1 if any message was not published.

mod cap;
mod publish;
mod seedlink;
mod station;

pub use cap::{cap_alert, CapConfig, CapStatus};
pub use publish::{MqttConfig, PublishStats, SinkConfig};
pub use station::{Accepted, Outgoing, Refused, Station, StationStats};

use std::path::PathBuf;
use std::time::Duration;

use firmware_core::Table;

use crate::products::replay::{ReplayConfig, ReplayError};

/// Why the gateway stopped or could not start.
#[derive(Debug, thiserror::Error)]
pub enum ListenError {
    /// A stream or bridge specification that does not parse.
    #[error("{option} = '{value}': {reason}")]
    Spec {
        /// The option.
        option: &'static str,
        /// Value given.
        value: String,
        /// Why.
        reason: String,
    },
    /// An evaluator could not be built.
    #[error("station {station}")]
    Evaluator {
        /// The station.
        station: String,
        /// Why.
        source: ReplayError,
    },
    /// Messages that were not published (each reported when it happened).
    #[error("{failed} messages were not published (counts above)")]
    Unpublished {
        /// How many.
        failed: u64,
    },
    /// The server does not carry a configured stream.
    #[error("the server {server} carries no stream {stream} (it carries: {available})")]
    UnknownStream {
        /// The server.
        server: String,
        /// The stream, `NET.STA.LOC.CHA`.
        stream: String,
        /// What it carries.
        available: String,
    },
    /// The server refused a subscription command.
    #[error("the server {server} refused the subscription of {station}: {reason}")]
    Refused {
        /// The server.
        server: String,
        /// The station.
        station: String,
        /// The server's reply.
        reason: String,
    },
    /// An output could not be opened.
    #[error("cannot open {path}")]
    Output {
        /// The file or directory.
        path: PathBuf,
        /// I/O error.
        source: std::io::Error,
    },
    /// The async runtime or the signal handlers could not be set up.
    #[error("cannot start the runtime")]
    Runtime(#[source] std::io::Error),
}

/// A station's channels: `NET.STA.LOC.CH1[,CH2][@AZ1,AZ2]`.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSpec {
    /// Network code.
    pub network: String,
    /// Station code.
    pub station: String,
    /// Location code (may be empty).
    pub location: String,
    /// One channel, or the two horizontal ones.
    pub channels: Vec<String>,
    /// Azimuths of the two channels' axes, degrees clockwise from north (two channels).
    pub axes: Option<(f64, f64)>,
}

impl StreamSpec {
    /// Parses `NET.STA.LOC.CH1[,CH2][@AZ1,AZ2]`; the azimuths default to 0 and 90 for
    /// channels ending in N and E.
    pub fn parse(s: &str) -> Result<StreamSpec, String> {
        let (ids, az) = match s.split_once('@') {
            Some((a, b)) => (a, Some(b)),
            None => (s, None),
        };
        let parts: Vec<&str> = ids.split('.').collect();
        let [net, sta, loc, cha] = parts[..] else {
            return Err("expected NET.STA.LOC.CH1[,CH2][@AZ1,AZ2] (LOC may be empty)".into());
        };
        let code = |c: &str, what: &str, max: usize, min: usize| {
            if (min..=max).contains(&c.len()) && c.bytes().all(|b| b.is_ascii_alphanumeric()) {
                Ok(c.to_string())
            } else {
                Err(format!(
                    "{what} '{c}': {min} to {max} letters or digits (no wildcards)"
                ))
            }
        };
        let channels: Vec<String> = cha
            .split(',')
            .map(|c| code(c, "channel", 3, 3))
            .collect::<Result<_, _>>()?;
        if channels.len() > 2 || (channels.len() == 2 && channels[0] == channels[1]) {
            return Err("one channel, or the two horizontal ones (CH1,CH2)".into());
        }
        let axes = match (channels.len(), az) {
            (1, None) => None,
            (1, Some(_)) => return Err("azimuths need two channels".into()),
            (_, Some(a)) => {
                let v: Vec<f64> = a
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .ok()
                    .filter(|v: &Vec<f64>| v.len() == 2 && v.iter().all(|d| d.is_finite()))
                    .ok_or("azimuths: two numbers in degrees, @AZ1,AZ2")?;
                Some((v[0], v[1]))
            }
            (_, None) => {
                let named = |c: &str| match c.as_bytes()[2] {
                    b'N' => Some(0.0),
                    b'E' => Some(90.0),
                    _ => None,
                };
                match (named(&channels[0]), named(&channels[1])) {
                    (Some(a), Some(b)) => Some((a, b)),
                    _ => {
                        return Err(format!(
                            "the axes of {} and {} are not in their names (N, E): give @AZ1,AZ2",
                            channels[0], channels[1]
                        ))
                    }
                }
            }
        };
        Ok(StreamSpec {
            network: code(net, "network", 2, 1)?,
            station: code(sta, "station", 5, 1)?,
            location: if loc.is_empty() {
                String::new()
            } else {
                code(loc, "location", 2, 2)?
            },
            channels,
            axes,
        })
    }

    /// `NET.STA`.
    pub fn key(&self) -> String {
        format!("{}.{}", self.network, self.station)
    }

    /// `NET.STA.LOC.CHA` of channel `i`.
    pub fn channel_id(&self, i: usize) -> String {
        format!(
            "{}.{}.{}.{}",
            self.network, self.station, self.location, self.channels[i]
        )
    }

    /// Index of the channel whose identifier is `id`.
    pub fn channel_index(&self, id: &str) -> Option<usize> {
        (0..self.channels.len()).find(|&i| self.channel_id(i) == id)
    }
}

/// A configured bridge: `ID:FREQ_HZ[:AZIMUTH]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeRef {
    /// Identifier (letters, digits, `-`, `_`): the last level of its MQTT topic.
    pub id: String,
    /// Frequency, Hz.
    pub freq_hz: f64,
    /// Transverse azimuth, degrees clockwise from north; `None`: unknown (or one channel).
    pub azimuth: Option<f64>,
    /// Whether an azimuth (or `unknown`) was given.
    pub azimuth_given: bool,
}

impl BridgeRef {
    /// Parses `ID:FREQ_HZ[:AZIMUTH]` (AZIMUTH in degrees or `unknown`); the frequency and
    /// azimuth are range-checked by the caller.
    pub fn parse(s: &str) -> Result<(BridgeRef, Option<String>), String> {
        let mut it = s.splitn(3, ':');
        let id = it.next().unwrap_or("");
        if id.is_empty()
            || id.len() > 32
            || !id
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
        {
            return Err("ID:FREQ_HZ[:AZIMUTH], the ID 1 to 32 letters, digits, `-` or `_`".into());
        }
        let freq: f64 = it
            .next()
            .and_then(|f| f.parse().ok())
            .ok_or("ID:FREQ_HZ[:AZIMUTH], FREQ_HZ a number")?;
        let az = it.next().map(str::to_string);
        Ok((
            BridgeRef {
                id: id.to_string(),
                freq_hz: freq,
                azimuth: None,
                azimuth_given: az.is_some(),
            },
            az,
        ))
    }
}

/// Everything the gateway runs with.
pub struct ListenConfig {
    /// `HOST:PORT` of the SeedLink server.
    pub server: String,
    /// The stations.
    pub streams: Vec<StreamSpec>,
    /// The bridges with their device configuration (the same for every station).
    pub bridges: Vec<(BridgeRef, ReplayConfig)>,
    /// The fragility table.
    pub table: Table,
    /// Longest lead of one channel over a silent one before the silent one is a gap, s.
    pub max_skew_s: f64,
    /// A connection without data for this long is re-opened.
    pub read_timeout: Duration,
    /// First and longest wait between connection attempts.
    pub backoff: (Duration, Duration),
    /// Where the messages go.
    pub sinks: SinkConfig,
    /// Stop after this long (tests and benchmarks); `None`: until SIGINT or SIGTERM.
    pub run_for: Option<Duration>,
    /// Check the configured streams against the server's `INFO STREAMS` list at the first
    /// connection (off for a server that does not answer INFO).
    pub check_streams: bool,
}

/// Counters at exit.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Per station: `NET.STA` and its counters.
    pub stations: Vec<(String, StationStats)>,
    /// Messages the evaluators' queues dropped (counted in their heartbeats).
    pub evaluator_dropped: u64,
    /// SeedLink packets received.
    pub packets: u64,
    /// Packets refused (corrupt record, unknown stream, other rate).
    pub packets_refused: u64,
    /// Connections opened after the first.
    pub reconnects: u64,
    /// Publication counters.
    pub publish: PublishStats,
    /// Per packet with samples: arrival to the last of its messages handed to every output,
    /// µs (at most a million kept).
    pub latency_us: Vec<u32>,
}

impl Summary {
    /// The `q` quantile of the latencies, µs (nearest rank).
    pub fn latency_quantile_us(&self, q: f64) -> Option<u32> {
        let mut v = self.latency_us.clone();
        v.sort_unstable();
        let n = v.len();
        (n > 0).then(|| v[((q * n as f64).ceil() as usize).clamp(1, n) - 1])
    }

    /// Whether every message was published.
    pub fn complete(&self) -> bool {
        self.publish.failed() == 0
    }
}

/// Builds the stations (every evaluator checked before anything is opened).
pub fn stations(cfg: &ListenConfig) -> Result<Vec<Station>, ListenError> {
    cfg.streams
        .iter()
        .map(|s| {
            Station::new(s.clone(), &cfg.bridges, &cfg.table, cfg.max_skew_s).map_err(|source| {
                ListenError::Evaluator {
                    station: s.key(),
                    source,
                }
            })
        })
        .collect()
}

/// Runs the gateway until stopped (module docs) on a single-threaded tokio runtime.
pub fn run(cfg: ListenConfig) -> Result<Summary, ListenError> {
    let stations = stations(&cfg)?;
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(ListenError::Runtime)?;
    rt.block_on(seedlink::serve(cfg, stations))
}
