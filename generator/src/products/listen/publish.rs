//! The gateway's outputs: JSON lines (stdout, a file), MQTT (QoS 1), CAP 1.2 files.
//!
//! Nothing is dropped without a count: a line that cannot be written, an MQTT message the
//! client cannot queue (broker unreachable and the queue full) and a CAP file that cannot be
//! written are each reported on stderr and counted; MQTT messages count as published once the
//! broker acknowledges them.

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use firmware_core::Message;
use rumqttc::{AsyncClient, Event, MqttOptions, Packet, QoS};

use super::cap::{self, CapConfig};
use super::station::Outgoing;
use super::ListenError;

/// The MQTT broker and topics.
#[derive(Debug, Clone, PartialEq)]
pub struct MqttConfig {
    /// Broker host.
    pub host: String,
    /// Broker port.
    pub port: u16,
    /// Topic prefix: messages on `PREFIX/NET.STA/BRIDGE`, CAP alerts on
    /// `PREFIX/NET.STA/BRIDGE/cap`.
    pub prefix: String,
    /// Client identifier.
    pub client_id: String,
    /// Messages the client queues while the broker is unreachable.
    pub queue: usize,
}

/// Where the messages go.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SinkConfig {
    /// JSON lines on stdout.
    pub stdout: bool,
    /// JSON lines appended to this file.
    pub file: Option<PathBuf>,
    /// MQTT.
    pub mqtt: Option<MqttConfig>,
    /// CAP 1.2 alerts for alarm messages.
    pub cap: Option<CapConfig>,
}

/// Publication counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PublishStats {
    /// Messages from the evaluators.
    pub messages: u64,
    /// JSON lines written (stdout and file each count).
    pub lines_written: u64,
    /// JSON lines that could not be written.
    pub lines_failed: u64,
    /// MQTT messages queued (messages and CAP alerts).
    pub mqtt_queued: u64,
    /// MQTT messages the broker acknowledged.
    pub mqtt_acked: u64,
    /// MQTT messages that could not be queued.
    pub mqtt_refused: u64,
    /// CAP alerts made.
    pub cap_alerts: u64,
    /// CAP files that could not be written.
    pub cap_failed: u64,
}

impl PublishStats {
    /// Messages (or copies) not published: failed lines, refused and unacknowledged MQTT
    /// messages, failed CAP files.
    pub fn failed(&self) -> u64 {
        self.lines_failed
            + self.mqtt_refused
            + self.mqtt_queued.saturating_sub(self.mqtt_acked)
            + self.cap_failed
    }
}

struct Mqtt {
    client: AsyncClient,
    prefix: String,
    acked: Arc<AtomicU64>,
    task: tokio::task::JoinHandle<()>,
}

/// The open outputs.
pub(super) struct Sinks {
    stdout: bool,
    file: Option<(PathBuf, std::io::BufWriter<std::fs::File>)>,
    mqtt: Option<Mqtt>,
    cap: Option<CapConfig>,
    stats: PublishStats,
}

impl Sinks {
    /// Opens the file, the CAP directory and the MQTT client (inside the runtime: its event
    /// loop is a task that reconnects with backoff and counts acknowledgements).
    pub(super) fn open(cfg: &SinkConfig) -> Result<Sinks, ListenError> {
        let file = match &cfg.file {
            None => None,
            Some(p) => {
                let f = std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(p)
                    .map_err(|source| ListenError::Output {
                        path: p.clone(),
                        source,
                    })?;
                Some((p.clone(), std::io::BufWriter::new(f)))
            }
        };
        if let Some(c) = &cfg.cap {
            if let Some(d) = &c.dir {
                std::fs::create_dir_all(d).map_err(|source| ListenError::Output {
                    path: d.clone(),
                    source,
                })?;
            }
        }
        let mqtt = cfg.mqtt.as_ref().map(|m| {
            let mut opts = MqttOptions::new(m.client_id.clone(), m.host.clone(), m.port);
            opts.set_keep_alive(Duration::from_secs(30));
            // persistent broker state (no clean start): what was not acknowledged before a
            // reconnect is sent again after it
            opts.set_clean_session(false);
            let (client, mut eventloop) = AsyncClient::new(opts, m.queue.max(10));
            let acked = Arc::new(AtomicU64::new(0));
            let counter = acked.clone();
            let broker = format!("{}:{}", m.host, m.port);
            let task = tokio::spawn(async move {
                let mut backoff = Duration::from_millis(500);
                let mut connected = false;
                loop {
                    match eventloop.poll().await {
                        Ok(Event::Incoming(Packet::PubAck(_))) => {
                            counter.fetch_add(1, Ordering::Relaxed);
                        }
                        Ok(Event::Incoming(Packet::ConnAck(_))) => {
                            if !connected {
                                eprintln!("listen: MQTT broker {broker} connected");
                            }
                            connected = true;
                            backoff = Duration::from_millis(500);
                        }
                        Ok(_) => {}
                        Err(e) => {
                            eprintln!(
                                "listen: MQTT broker {broker}: {e}; retrying in {:.1} s",
                                backoff.as_secs_f64()
                            );
                            connected = false;
                            tokio::time::sleep(backoff).await;
                            backoff = (backoff * 2).min(Duration::from_secs(30));
                        }
                    }
                }
            });
            Mqtt {
                client,
                prefix: m.prefix.clone(),
                acked,
                task,
            }
        });
        Ok(Sinks {
            stdout: cfg.stdout,
            file,
            mqtt,
            cap: cfg.cap.clone(),
            stats: PublishStats::default(),
        })
    }

    fn mqtt_send(&mut self, topic: String, payload: Vec<u8>) {
        let Some(m) = &self.mqtt else { return };
        match m
            .client
            .try_publish(&topic, QoS::AtLeastOnce, false, payload)
        {
            Ok(()) => self.stats.mqtt_queued += 1,
            Err(e) => {
                self.stats.mqtt_refused += 1;
                eprintln!(
                    "listen: MQTT message on {topic} not queued ({e}); {} refused so far",
                    self.stats.mqtt_refused
                );
            }
        }
    }

    /// Publishes `out` on every output.
    pub(super) fn publish(&mut self, out: &[Outgoing]) {
        if out.is_empty() {
            return;
        }
        self.stats.messages += out.len() as u64;
        if self.stdout {
            let mut so = std::io::stdout().lock();
            for o in out {
                match writeln!(so, "{}", o.line) {
                    Ok(()) => self.stats.lines_written += 1,
                    Err(e) => {
                        self.stats.lines_failed += 1;
                        eprintln!("listen: cannot write to stdout: {e}");
                    }
                }
            }
            if let Err(e) = so.flush() {
                eprintln!("listen: cannot flush stdout: {e}");
            }
        }
        if let Some((path, f)) = &mut self.file {
            let mut ok = 0u64;
            let mut err = None;
            for o in out {
                match writeln!(f, "{}", o.line) {
                    Ok(()) => ok += 1,
                    Err(e) => err = Some(e),
                }
            }
            if let Err(e) = f.flush() {
                err = Some(e);
                ok = 0;
            }
            self.stats.lines_written += ok;
            if let Some(e) = err {
                self.stats.lines_failed += out.len() as u64 - ok;
                eprintln!("listen: cannot write {}: {e}", path.display());
            }
        }
        for o in out {
            if let Some(m) = &self.mqtt {
                let topic = format!("{}/{}/{}", m.prefix, o.station, o.bridge);
                self.mqtt_send(topic, o.line.clone().into_bytes());
            }
            if let (Some(c), Message::Alarm { .. }) = (&self.cap, &o.message) {
                let Some(xml) = cap::cap_alert(c, o) else {
                    continue;
                };
                self.stats.cap_alerts += 1;
                if let Some(d) = &c.dir {
                    let p = d.join(format!("{}.xml", cap::identifier(c, o)));
                    if let Err(e) = std::fs::write(&p, &xml) {
                        self.stats.cap_failed += 1;
                        eprintln!("listen: cannot write {}: {e}", p.display());
                    }
                }
                if let Some(m) = &self.mqtt {
                    let topic = format!("{}/{}/{}/cap", m.prefix, o.station, o.bridge);
                    self.mqtt_send(topic, xml.into_bytes());
                }
            }
        }
    }

    /// Waits up to `wait` for the broker's acknowledgements, disconnects and returns the
    /// counters.
    pub(super) async fn finish(mut self, wait: Duration) -> PublishStats {
        if let Some(m) = self.mqtt.take() {
            let deadline = tokio::time::Instant::now() + wait;
            while m.acked.load(Ordering::Relaxed) < self.stats.mqtt_queued
                && tokio::time::Instant::now() < deadline
            {
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            self.stats.mqtt_acked = m.acked.load(Ordering::Relaxed);
            let _ = m.client.try_disconnect();
            tokio::time::sleep(Duration::from_millis(50)).await;
            m.task.abort();
        }
        if let Some((path, f)) = &mut self.file {
            if let Err(e) = f.flush() {
                eprintln!("listen: cannot write {}: {e}", path.display());
            }
        }
        self.stats
    }
}
