//! `generator device decode`: a device's frame stream (COBS/postcard) to JSON lines.
use std::io::{Read, Write};
use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::cli::config;
use crate::products::decode::DecodeError;

/// Arguments of `generator device decode`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator device replay suite:5 --bridge-freq 2 --table t.drft --frames f.bin && generator device decode f.bin --rate 100\n\n\
One JSON object per frame on standard output (fields in the generator::products::decode docs), with `utc` \
times after the stream's time base; a frame that does not decode is an {\"type\":\"error\",...} line \
and decoding goes on. A summary goes to standard error. With --max-silence S every gap of more than \
S s between a channel's heartbeats (the receiver rule: recommended S = 2 x the heartbeat period plus \
the link latency), a stream without heartbeats, and a rise of the dropped-message count are \
{\"type\":\"silence\"/\"dropped\",...} lines, and the exit status is 1."
)]
pub struct DecodeArgs {
    /// File of frames (`-` for standard input).
    pub file: PathBuf,
    /// Device sample rate (Hz): adds `t_s` to every line (default: the stream's time base).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Receiver liveness check: no heartbeat of a channel for more than this many seconds
    /// (stream time) is a fault; exit status 1 if one is found.
    #[arg(long)]
    pub max_silence: Option<f64>,
}

/// Reads, decodes, prints.
pub fn run(a: DecodeArgs) -> Result<(), CliError> {
    let rate = a.rate.map(|r| config::positive("--rate", r)).transpose()?;
    let max_silence = a
        .max_silence
        .map(|m| config::positive("--max-silence", m))
        .transpose()?;
    let bytes = if a.file.as_os_str() == "-" {
        let mut b = Vec::new();
        std::io::stdin()
            .read_to_end(&mut b)
            .map_err(|source| DecodeError::Read {
                path: a.file.clone(),
                source,
            })?;
        b
    } else {
        std::fs::read(&a.file).map_err(|source| DecodeError::Read {
            path: a.file.clone(),
            source,
        })?
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let s = crate::products::decode::decode_to_json_lines(&bytes, rate, &mut out)?;
    eprintln!(
        "{} frames decoded, {} refused, {} trailing bytes without a delimiter",
        s.frames, s.refused, s.trailing
    );
    if let Some(max_silence_s) = max_silence {
        let (frames, _) = crate::products::decode::decode_frames(&bytes);
        let r = crate::products::decode::stream_rate(&frames, rate).ok_or(DecodeError::NoRate)?;
        let faults = crate::products::decode::liveness_faults(&frames, r, max_silence_s);
        for f in &faults {
            writeln!(out, "{f}").map_err(DecodeError::Write)?;
        }
        out.flush().map_err(DecodeError::Write)?;
        if !faults.is_empty() {
            return Err(DecodeError::Liveness {
                count: faults.len(),
                max_silence_s,
            }
            .into());
        }
        eprintln!("liveness: every channel's heartbeats within {max_silence_s} s");
    }
    Ok(())
}
