//! `generator device listen`: the SeedLink gateway (`products::listen`).
use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, ValueEnum};
use firmware_core::Mode;

use super::replay::{parse_azimuth, DeviceArgs, SensorMode};
use super::CliError;
use crate::cli::config;
use crate::products::listen::{
    self, BridgeRef, CapConfig, CapStatus, ListenConfig, ListenError, MqttConfig, SinkConfig,
    StreamSpec,
};
use crate::products::replay;

/// CAP `status` of the alerts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CapStatusArg {
    /// Actionable.
    Actual,
    /// An exercise.
    Exercise,
    /// A technical test: recipients disregard.
    Test,
}

/// Arguments of `generator device listen`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
generator device listen --server 127.0.0.1:18000 --stream XX.BR01.00.HNN,HNE --bridge viaduct-3:2.9:30 --mode ground --rate 100 --heartbeat 1 --json\n  \
generator device listen --server seedlink.example.org:18000 --stream XX.BR01.00.HN1,HN2@15,105 --bridge b1:2.0:unknown --bridge b2:3.1:40 --mode ground --rate 200 --heartbeat 1 --mqtt 127.0.0.1:1883 --cap-dir alerts --messages messages.jsonl\n\n\
One evaluator per station (--stream, repeatable) and bridge (--bridge ID:FREQ_HZ[:AZIMUTH], repeatable; \
AZIMUTH of the bridge's transverse direction, degrees clockwise from north, or `unknown` in ground mode), \
built as `generator device replay` builds it; the first record's start is the time base. Every message is one JSON \
line {\"bridge\",\"message\",\"station\"}, `message` the object `generator device replay --json` prints, on stdout \
(--json), appended to --messages, and on MQTT topic PREFIX/NET.STA/BRIDGE (QoS 1; CAP alerts on .../cap). \
Alarms also give CAP 1.2 alerts (--cap-dir, MQTT). Receiver rule: no heartbeat of a bridge for two periods \
plus the link latency is a fault, never safe. Stops at SIGINT/SIGTERM (or --run-for) with a summary on \
stderr; exit status 1 if a message could not be published.")]
pub struct ListenArgs {
    /// SeedLink server, HOST:PORT.
    #[arg(long)]
    pub server: String,
    /// A station's channels: NET.STA.LOC.CH1[,CH2][@AZ1,AZ2] (empty LOC as `..`; the two
    /// horizontal channels, their axes' azimuths from the names N/E or @AZ1,AZ2). Repeatable.
    #[arg(long = "stream", required = true)]
    pub streams: Vec<String>,
    /// A bridge: ID:FREQ_HZ[:AZIMUTH] (AZIMUTH degrees or `unknown`, needed with two
    /// channels). Repeatable; every station evaluates every bridge.
    #[arg(long = "bridge", required = true)]
    pub bridges: Vec<String>,
    /// Sensor on the deck or on the ground.
    #[arg(long, value_enum, default_value_t = SensorMode::Ground)]
    pub mode: SensorMode,
    /// The stations' sample rate (Hz, 50..1000); a record at another rate is refused.
    #[arg(long)]
    pub rate: f64,
    /// Bridge damping, table, sensor, alarm levels, event detection, heartbeat.
    #[command(flatten)]
    pub device: DeviceArgs,
    /// JSON lines on standard output.
    #[arg(long = "json", alias = "json-stdout")]
    pub json_stdout: bool,
    /// JSON lines appended to this file.
    #[arg(long = "messages", alias = "out", value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// MQTT broker, HOST:PORT.
    #[arg(long)]
    pub mqtt: Option<String>,
    /// MQTT topic prefix.
    #[arg(long, default_value = "railway-bridges")]
    pub mqtt_prefix: String,
    /// MQTT client identifier.
    #[arg(long, default_value = "generator-listen")]
    pub mqtt_client_id: String,
    /// CAP 1.2 alerts as files in this directory.
    #[arg(long)]
    pub cap_dir: Option<PathBuf>,
    /// CAP `sender`: the gateway's identifier.
    #[arg(long, default_value = "generator-listen")]
    pub cap_sender: String,
    /// CAP `status`.
    #[arg(long, value_enum, default_value_t = CapStatusArg::Actual)]
    pub cap_status: CapStatusArg,
    /// Longest lead of a channel over a silent one before the silent one is a gap (s).
    #[arg(
        long = "max-skew",
        value_name = "MAX_SKEW",
        alias = "max-skew-s",
        default_value_t = 10.0
    )]
    pub max_skew_s: f64,
    /// A connection without data for this long is re-opened (s).
    #[arg(
        long = "read-timeout",
        value_name = "READ_TIMEOUT",
        alias = "read-timeout-s",
        default_value_t = 60.0
    )]
    pub read_timeout_s: f64,
    /// Longest wait between connection attempts (s); the first is 0.5 s, doubling.
    #[arg(
        long = "retry-max",
        value_name = "RETRY_MAX",
        alias = "retry-max-s",
        default_value_t = 30.0
    )]
    pub retry_max_s: f64,
    /// Do not check the streams against the server's INFO STREAMS list (for a server that
    /// restricts INFO; an unknown stream is then only silence, which receivers read as a fault).
    #[arg(long)]
    pub no_stream_check: bool,
    /// Stop after this long (s); default: at SIGINT or SIGTERM.
    #[arg(long = "run-for", value_name = "RUN_FOR", alias = "run-for-s")]
    pub run_for_s: Option<f64>,
}

fn spec_err(option: &'static str, value: &str, reason: String) -> CliError {
    ListenError::Spec {
        option,
        value: value.to_string(),
        reason,
    }
    .into()
}

fn host_port(option: &'static str, v: &str) -> Result<(String, u16), CliError> {
    match v.rsplit_once(':') {
        Some((h, p)) if !h.is_empty() => match p.parse::<u16>() {
            Ok(port) if port > 0 => Ok((h.to_string(), port)),
            _ => Err(spec_err(option, v, "HOST:PORT, PORT 1..65535".into())),
        },
        _ => Err(spec_err(option, v, "HOST:PORT".into())),
    }
}

/// The validated gateway configuration.
pub fn config(a: &ListenArgs) -> Result<ListenConfig, CliError> {
    host_port("--server", &a.server)?;
    let mode = match a.mode {
        SensorMode::Deck => Mode::Deck,
        SensorMode::Ground => Mode::Ground,
    };
    let streams: Vec<StreamSpec> = a
        .streams
        .iter()
        .map(|s| StreamSpec::parse(s).map_err(|r| spec_err("--stream", s, r)))
        .collect::<Result<_, _>>()?;
    let mut keys: Vec<String> = streams.iter().map(StreamSpec::key).collect();
    keys.sort();
    if let Some(w) = keys.windows(2).find(|w| w[0] == w[1]) {
        return Err(spec_err(
            "--stream",
            &w[0],
            "a station given twice (one --stream per station)".into(),
        ));
    }
    let two = streams.iter().any(|s| s.channels.len() == 2);
    let one = streams.iter().any(|s| s.channels.len() == 1);
    if two && one {
        return Err(spec_err(
            "--stream",
            &a.streams.join(" "),
            "streams of one and of two channels mixed: the bridges' azimuths apply to all".into(),
        ));
    }
    let (table, _) = replay::load_table(a.device.table.as_deref())?;
    let mut bridges = Vec::new();
    for b in &a.bridges {
        let (mut r, az) = BridgeRef::parse(b).map_err(|e| spec_err("--bridge", b, e))?;
        if bridges.iter().any(|(x, _): &(BridgeRef, _)| x.id == r.id) {
            return Err(spec_err("--bridge", b, "a bridge ID given twice".into()));
        }
        match (&az, two) {
            (Some(_), false) => {
                return Err(spec_err(
                    "--bridge",
                    b,
                    "an azimuth needs streams of two channels (one channel is the transverse one)"
                        .into(),
                ))
            }
            (None, true) => return Err(spec_err(
                "--bridge",
                b,
                "two-channel streams need the bridge's azimuth, ID:FREQ_HZ:AZIMUTH (or `unknown`)"
                    .into(),
            )),
            _ => {}
        }
        if let Some(v) = &az {
            r.azimuth = parse_azimuth("--bridge", v)?;
            if mode == Mode::Deck && r.azimuth.is_none() {
                return Err(replay::ReplayError::DeckNeedsAzimuth.into());
            }
        }
        let cfg = a.device.config(mode, "--bridge", r.freq_hz, a.rate)?;
        replay::check_config(&cfg, &table).map_err(|e| spec_err("--bridge", b, e.to_string()))?;
        bridges.push((r, cfg));
    }
    let max_skew_s = config::in_range("--max-skew", a.max_skew_s, 0.0, 600.0, "s")?;
    let read_timeout = config::in_range("--read-timeout", a.read_timeout_s, 1.0, 3600.0, "s")?;
    let retry_max = config::in_range("--retry-max", a.retry_max_s, 0.5, 3600.0, "s")?;
    let run_for = a
        .run_for_s
        .map(|t| config::in_range("--run-for", t, 0.0, 1e7, "s"))
        .transpose()?;
    let mqtt = match &a.mqtt {
        None => None,
        Some(m) => {
            let (host, port) = host_port("--mqtt", m)?;
            let bad = |c: char| matches!(c, '#' | '+' | '\0') || c.is_whitespace();
            if a.mqtt_prefix.is_empty() || a.mqtt_prefix.contains(bad) {
                return Err(spec_err(
                    "--mqtt-prefix",
                    &a.mqtt_prefix,
                    "a topic without wildcards (#, +) or spaces".into(),
                ));
            }
            Some(MqttConfig {
                host,
                port,
                prefix: a.mqtt_prefix.trim_end_matches('/').to_string(),
                client_id: a.mqtt_client_id.clone(),
                queue: 100_000,
            })
        }
    };
    if a.cap_sender.is_empty() || a.cap_sender.contains([' ', ',', '<', '&', '/']) {
        return Err(spec_err(
            "--cap-sender",
            &a.cap_sender,
            "an identifier without spaces, commas, `<`, `&` or `/`".into(),
        ));
    }
    let cap = (a.cap_dir.is_some() || mqtt.is_some()).then(|| CapConfig {
        sender: a.cap_sender.clone(),
        status: match a.cap_status {
            CapStatusArg::Actual => CapStatus::Actual,
            CapStatusArg::Exercise => CapStatus::Exercise,
            CapStatusArg::Test => CapStatus::Test,
        },
        dir: a.cap_dir.clone(),
    });
    if !a.json_stdout && a.out.is_none() && mqtt.is_none() && a.cap_dir.is_none() {
        return Err(spec_err(
            "--json",
            "",
            "no output: give --json, --messages, --mqtt or --cap-dir".into(),
        ));
    }
    Ok(ListenConfig {
        server: a.server.clone(),
        streams,
        bridges,
        table,
        max_skew_s,
        read_timeout: Duration::from_secs_f64(read_timeout),
        backoff: (
            Duration::from_millis(500),
            Duration::from_secs_f64(retry_max),
        ),
        sinks: SinkConfig {
            stdout: a.json_stdout,
            file: a.out.clone(),
            mqtt,
            cap,
        },
        run_for: run_for.map(Duration::from_secs_f64),
        check_streams: !a.no_stream_check,
    })
}

/// Validates, runs until stopped, prints the summary.
pub fn run(a: ListenArgs) -> Result<(), CliError> {
    let cfg = config(&a)?;
    let s = listen::run(cfg)?;
    for (k, st) in &s.stations {
        eprintln!(
            "listen: {k}: {} records, {} samples evaluated, {} gap samples, {} repeated samples dropped, {} records refused",
            st.records, st.samples, st.gap_samples, st.overlap_samples, st.refused
        );
    }
    let p = s.publish;
    eprintln!(
        "listen: {} packets ({} refused), {} reconnections; {} messages ({} dropped by the evaluators' queues); \
         {} JSON lines written, {} failed; MQTT {} queued, {} acknowledged, {} refused; {} CAP alerts, {} files failed",
        s.packets,
        s.packets_refused,
        s.reconnects,
        p.messages,
        s.evaluator_dropped,
        p.lines_written,
        p.lines_failed,
        p.mqtt_queued,
        p.mqtt_acked,
        p.mqtt_refused,
        p.cap_alerts,
        p.cap_failed
    );
    if let (Some(p50), Some(p99)) = (s.latency_quantile_us(0.5), s.latency_quantile_us(0.99)) {
        eprintln!(
            "listen: packet arrival to publication: p50 {p50} us, p99 {p99} us ({} packets)",
            s.latency_us.len()
        );
    }
    if !s.complete() {
        return Err(ListenError::Unpublished {
            failed: s.publish.failed(),
        }
        .into());
    }
    Ok(())
}
