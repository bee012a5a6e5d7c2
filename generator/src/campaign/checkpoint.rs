//! Durable, append-only checkpoint of finished campaign work.
//!
//! One JSON object per line. The first line is a header naming the format and the hash of
//! the campaign settings and inputs; every further line is one finished unit of work,
//! `{"key": .., "value": .., "sha256": ..}`, written with a single `write_all` followed by
//! `sync_data`, so a kill can leave at most one partial last line.
//!
//! `sha256` is the SHA-256 (hex) of the settings hash, a newline and the line's
//! `{"key":..,"value":..}` as serialised: an edited number, a line copied from another
//! campaign's checkpoint or a flipped byte is refused on resume and on merge, naming the file
//! and the line. It detects edits and corruption; it is not a signature (anyone can recompute
//! it), and each entry is also checked for consistency by the caller's check (for the
//! campaign: [`crate::campaign::PairResult::check`]).
//!
//! On reading, only a final line without its newline (a write the kill interrupted) is dropped,
//! with a notice, and its work is redone; any other bad line (not UTF-8, not JSON, wrong
//! checksum, inconsistent, a key twice with different values) is an error naming the line. A
//! header with other settings is refused rather than mixed in. Checkpoints of the format before
//! the checksums (`derail-checkpoint-v1`) are refused: their entries cannot be verified.

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Format tag of the header line.
pub const FORMAT: &str = "derail-checkpoint-v2";

/// Format tag of the checkpoints written before the line checksums.
pub const FORMAT_V1: &str = "derail-checkpoint-v1";

/// Checks one entry read back: `Err` says what is inconsistent.
pub type EntryCheck<'a, K, V> = &'a dyn Fn(&K, &V) -> Result<(), String>;

/// Checkpoint errors.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// I/O on the checkpoint file.
    #[error("checkpoint {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The header does not match this campaign.
    #[error("checkpoint {path} was made by another campaign (settings hash {found}, this campaign {expected}); use another output folder or delete it")]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// Hash in the file.
        found: String,
        /// Hash of this campaign.
        expected: String,
    },
    /// Another process (or another open checkpoint of this one) holds the file.
    #[error("checkpoint {path} is in use by another running campaign (the file is locked); wait for it to finish or give this one another output folder")]
    Locked {
        /// The file.
        path: PathBuf,
    },
    /// A line of the file is not valid.
    #[error("checkpoint {path} line {line}: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    settings_hash: String,
}

#[derive(Serialize)]
struct EntryRef<'a, K, V> {
    key: &'a K,
    value: &'a V,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EntryLine<K, V> {
    key: K,
    value: V,
    sha256: String,
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

/// The checksum of an entry's `{"key":..,"value":..}` text in a campaign.
fn checksum(settings_hash: &str, body: &str) -> String {
    let mut h = Sha256::new();
    h.update(settings_hash.as_bytes());
    h.update(b"\n");
    h.update(body.as_bytes());
    hex(&h.finalize())
}

/// One entry line with its checksum and newline.
fn entry_line<K: Serialize, V: Serialize>(
    settings_hash: &str,
    key: &K,
    value: &V,
) -> Result<String, serde_json::Error> {
    let body = serde_json::to_string(&EntryRef { key, value })?;
    let sum = checksum(settings_hash, &body);
    // `body` is a JSON object: its closing brace makes room for the checksum field
    Ok(format!(
        "{},\"sha256\":\"{sum}\"}}\n",
        &body[..body.len() - 1]
    ))
}

/// What reading a checkpoint found.
struct Parsed<K, V> {
    /// The finished entries.
    done: BTreeMap<K, V>,
    /// Bytes of the file up to the end of the last valid line (0: no valid header).
    valid_len: u64,
}

/// Reads the lines of a checkpoint (see the module docs for what is dropped and what refused).
fn parse<K, V>(
    path: &Path,
    bytes: &[u8],
    settings_hash: &str,
    check: EntryCheck<'_, K, V>,
) -> Result<Parsed<K, V>, CheckpointError>
where
    K: Ord + Serialize + DeserializeOwned,
    V: PartialEq + Serialize + DeserializeOwned,
{
    let mut done = BTreeMap::new();
    let mut first_line: BTreeMap<Vec<u8>, usize> = BTreeMap::new();
    let mut valid_len: u64 = 0;
    let mut rest = bytes;
    let mut no = 0usize;
    while !rest.is_empty() {
        no += 1;
        let (line, complete) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => {
                let (l, r) = rest.split_at(i + 1);
                rest = r;
                (&l[..i], true)
            }
            None => {
                let l = rest;
                rest = &[];
                (l, false)
            }
        };
        let corrupt = |message: String| CheckpointError::Corrupt {
            path: path.to_path_buf(),
            line: no,
            message,
        };
        if !complete {
            // the one thing a kill can leave: a final line without its newline
            eprintln!(
                "notice: checkpoint {} line {no}: an interrupted final line ({} bytes, no newline) is dropped; its work is redone",
                path.display(),
                line.len()
            );
            break;
        }
        let text = std::str::from_utf8(line)
            .map_err(|e| corrupt(format!("not UTF-8 text ({e})")))?
            .trim_end_matches('\r');
        if no == 1 {
            let h: Header = serde_json::from_str(text)
                .map_err(|e| corrupt(format!("not a checkpoint header: {e}")))?;
            if h.format == FORMAT_V1 {
                return Err(corrupt(format!(
                    "format {FORMAT_V1} has no line checksums, so its entries cannot be verified; \
                     finish it with the generator that wrote it, or delete the checkpoint (or \
                     choose another output folder) to run the campaign afresh"
                )));
            }
            if h.format != FORMAT {
                return Err(corrupt(format!(
                    "unknown format `{}` (expected {FORMAT})",
                    h.format
                )));
            }
            if h.settings_hash != settings_hash {
                return Err(CheckpointError::Mismatch {
                    path: path.to_path_buf(),
                    found: h.settings_hash,
                    expected: settings_hash.to_string(),
                });
            }
            valid_len += line.len() as u64 + 1;
            continue;
        }
        let e: EntryLine<K, V> = serde_json::from_str(text).map_err(|e| corrupt(e.to_string()))?;
        let body = serde_json::to_string(&EntryRef {
            key: &e.key,
            value: &e.value,
        })
        .map_err(|e| corrupt(e.to_string()))?;
        if checksum(settings_hash, &body) != e.sha256 {
            return Err(corrupt(
                "checksum mismatch: the line was edited or damaged after it was written".into(),
            ));
        }
        check(&e.key, &e.value).map_err(|m| corrupt(format!("inconsistent entry: {m}")))?;
        let key_text = serde_json::to_vec(&e.key).map_err(|e| corrupt(e.to_string()))?;
        if let Some(old) = done.get(&e.key) {
            if *old != e.value {
                return Err(corrupt(format!(
                    "key {} already finished at line {} with another value",
                    String::from_utf8_lossy(&key_text),
                    first_line.get(&key_text).copied().unwrap_or(0)
                )));
            }
        } else {
            first_line.insert(key_text, no);
            done.insert(e.key, e.value);
        }
        valid_len += line.len() as u64 + 1;
    }
    Ok(Parsed { done, valid_len })
}

/// An open checkpoint: the finished entries and an append handle.
pub struct Checkpoint<K, V> {
    path: PathBuf,
    file: File,
    settings_hash: String,
    done: BTreeMap<K, V>,
}

impl<K, V> Checkpoint<K, V>
where
    K: Ord + Clone + Serialize + DeserializeOwned,
    V: Clone + PartialEq + Serialize + DeserializeOwned,
{
    /// Open (or create) the checkpoint at `path` for a campaign whose settings hash to
    /// `settings_hash`, returning the entries already finished; each is verified by its
    /// checksum and by `check`.
    pub fn open(
        path: &Path,
        settings_hash: &str,
        check: EntryCheck<'_, K, V>,
    ) -> Result<Self, CheckpointError> {
        let io = |source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        };
        // Open (or create) and lock first, then read: a second campaign on the same folder
        // would otherwise cut the file back to its own view of the last complete line while
        // the first is still appending. The lock (advisory, whole file) lives as long as the
        // returned checkpoint and ends with the process however it ends. On a file system
        // without locks the checkpoint works unlocked.
        let mut file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(CheckpointError::Locked {
                    path: path.to_path_buf(),
                })
            }
            Err(std::fs::TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(io)?;
        let Parsed { done, valid_len } = parse(path, &bytes, settings_hash, check)?;
        file.set_len(valid_len).map_err(io)?;
        use std::io::Seek;
        file.seek(std::io::SeekFrom::End(0)).map_err(io)?;
        if valid_len == 0 {
            let h = Header {
                format: FORMAT.into(),
                settings_hash: settings_hash.into(),
            };
            let mut s = serde_json::to_string(&h).expect("header serialises");
            s.push('\n');
            file.write_all(s.as_bytes()).map_err(io)?;
            file.sync_data().map_err(io)?;
        }
        Ok(Checkpoint {
            path: path.to_path_buf(),
            file,
            settings_hash: settings_hash.to_string(),
            done,
        })
    }

    /// Entries finished so far, ordered by key.
    pub fn done(&self) -> &BTreeMap<K, V> {
        &self.done
    }

    /// True when `key` is finished.
    pub fn contains(&self, key: &K) -> bool {
        self.done.contains_key(key)
    }

    /// Append one finished entry durably (written and synced before returning).
    pub fn append(&mut self, key: K, value: V) -> Result<(), CheckpointError> {
        let s = entry_line(&self.settings_hash, &key, &value).map_err(|e| {
            CheckpointError::Corrupt {
                path: self.path.clone(),
                line: 0,
                message: e.to_string(),
            }
        })?;
        let path = self.path.clone();
        self.file
            .write_all(s.as_bytes())
            .map_err(|source| CheckpointError::Io {
                path: path.clone(),
                source,
            })?;
        self.file
            .sync_data()
            .map_err(|source| CheckpointError::Io { path, source })?;
        self.done.insert(key, value);
        Ok(())
    }

    /// Consume, returning the finished entries.
    pub fn into_done(self) -> BTreeMap<K, V> {
        self.done
    }
}

/// Read the finished entries of a checkpoint without opening it for writing (for merging
/// shards). The header must carry `settings_hash`; every entry is verified as on resume.
pub fn read_entries<K, V>(
    path: &Path,
    settings_hash: &str,
    check: EntryCheck<'_, K, V>,
) -> Result<BTreeMap<K, V>, CheckpointError>
where
    K: Ord + Clone + Serialize + DeserializeOwned,
    V: Clone + PartialEq + Serialize + DeserializeOwned,
{
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    entries_from_bytes(path, &bytes, settings_hash, check)
}

/// [`read_entries`] on the bytes of a checkpoint file (`path` only names it in errors).
pub fn entries_from_bytes<K, V>(
    path: &Path,
    bytes: &[u8],
    settings_hash: &str,
    check: EntryCheck<'_, K, V>,
) -> Result<BTreeMap<K, V>, CheckpointError>
where
    K: Ord + Clone + Serialize + DeserializeOwned,
    V: Clone + PartialEq + Serialize + DeserializeOwned,
{
    let parsed = parse(path, bytes, settings_hash, check)?;
    if parsed.valid_len == 0 {
        return Err(CheckpointError::Corrupt {
            path: path.to_path_buf(),
            line: 1,
            message: "no complete header line".into(),
        });
    }
    Ok(parsed.done)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ckpt-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_file(&d);
        d
    }

    fn any<K, V>(_: &K, _: &V) -> Result<(), String> {
        Ok(())
    }

    fn open<V>(p: &Path, h: &str) -> Result<Checkpoint<u32, V>, CheckpointError>
    where
        V: Clone + PartialEq + Serialize + DeserializeOwned,
    {
        Checkpoint::open(p, h, &any)
    }

    /// A checkpoint of `h` with entries 1 -> 1.5 and 2 -> 2.5.
    fn two_entries(name: &str, h: &str) -> PathBuf {
        let p = tmp(name);
        let mut c = open::<f64>(&p, h).unwrap();
        c.append(1, 1.5).unwrap();
        c.append(2, 2.5).unwrap();
        p
    }

    fn corrupt_line(r: Result<Checkpoint<u32, f64>, CheckpointError>) -> (usize, String) {
        match r {
            Err(CheckpointError::Corrupt { line, message, .. }) => (line, message),
            Err(e) => panic!("expected Corrupt, got {e}"),
            Ok(_) => panic!("expected Corrupt, the checkpoint was accepted"),
        }
    }

    #[test]
    fn resumes_with_finished_entries_and_drops_a_torn_line() {
        let p = tmp("torn");
        {
            let mut c: Checkpoint<(u32, u32), f64> = Checkpoint::open(&p, "abc", &any).unwrap();
            c.append((0, 1), 0.25).unwrap();
            c.append((1, 0), 1.0 / 3.0).unwrap();
        }
        // simulate a kill in the middle of a write
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"{\"key\":[2,2],\"va").unwrap();
        drop(f);
        let mut c: Checkpoint<(u32, u32), f64> = Checkpoint::open(&p, "abc", &any).unwrap();
        assert_eq!(c.done().len(), 2);
        assert_eq!(c.done()[&(1, 0)], 1.0 / 3.0, "f64 must round-trip exactly");
        c.append((2, 2), 7.5).unwrap();
        drop(c);
        let all: BTreeMap<(u32, u32), f64> = read_entries(&p, "abc", &any).unwrap();
        assert_eq!(all.len(), 3);
        assert_eq!(all[&(2, 2)], 7.5);
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_is_open_and_nothing_is_lost() {
        let p = tmp("locked");
        let mut a: Checkpoint<u32, f64> = open(&p, "h").unwrap();
        a.append(1, 1.5).unwrap();
        // a second campaign on the same folder (here: a second open file, as another process
        // would have) must not truncate or interleave with the first
        match open::<f64>(&p, "h") {
            Err(CheckpointError::Locked { path }) => assert_eq!(path, p),
            Err(e) => panic!("expected Locked, got {e}"),
            Ok(_) => panic!("a second writer was let in"),
        }
        a.append(2, 2.5).unwrap();
        drop(a);
        // the lock ends with the first; everything it wrote is there
        let b: Checkpoint<u32, f64> = open(&p, "h").unwrap();
        assert_eq!(b.done().len(), 2);
        assert_eq!(b.done()[&2], 2.5);
        drop(b);
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn refuses_another_campaign_and_corruption() {
        let p = two_entries("mismatch", "one");
        assert!(matches!(
            open::<f64>(&p, "two"),
            Err(CheckpointError::Mismatch { .. })
        ));
        // corrupt a middle line
        let text = std::fs::read_to_string(&p)
            .unwrap()
            .replace("\"key\":1", "\"kex\":1");
        std::fs::write(&p, text).unwrap();
        assert_eq!(corrupt_line(open(&p, "one")).0, 2);
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn an_edited_value_in_a_valid_line_is_refused_with_its_line() {
        let p = two_entries("edited", "h");
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains("\"value\":2.5"), "{text}");
        std::fs::write(&p, text.replace("\"value\":2.5", "\"value\":2.4")).unwrap();
        let (line, msg) = corrupt_line(open(&p, "h"));
        assert_eq!(line, 3);
        assert!(msg.contains("checksum"), "{msg}");
        // read-only (merge) reading refuses it the same way
        match read_entries::<u32, f64>(&p, "h", &any) {
            Err(CheckpointError::Corrupt { line: 3, .. }) => {}
            other => panic!("expected line 3 refused, got {:?}", other.map(|m| m.len())),
        }
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_line_copied_from_another_campaign_is_refused() {
        let a = two_entries("copy-a", "campaign-a");
        let b = two_entries("copy-b", "campaign-b");
        let line_a = std::fs::read_to_string(&a)
            .unwrap()
            .lines()
            .nth(1)
            .unwrap()
            .to_string();
        let mut text_b: Vec<String> = std::fs::read_to_string(&b)
            .unwrap()
            .lines()
            .map(str::to_string)
            .collect();
        text_b[1] = line_a;
        std::fs::write(&b, text_b.join("\n") + "\n").unwrap();
        assert_eq!(corrupt_line(open(&b, "campaign-b")).0, 2);
        std::fs::remove_file(&a).unwrap();
        std::fs::remove_file(&b).unwrap();
    }

    #[test]
    fn a_complete_last_line_that_is_not_utf8_is_an_error_naming_it() {
        let p = two_entries("utf8", "h");
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"{\"key\":3,\"value\":\xff\xfe}\n").unwrap();
        drop(f);
        let (line, msg) = corrupt_line(open(&p, "h"));
        assert_eq!(line, 4);
        assert!(msg.contains("UTF-8"), "{msg}");
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_torn_last_line_that_is_not_utf8_is_dropped_and_redone() {
        let p = two_entries("utf8-torn", "h");
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"{\"key\":3,\"value\":\xff").unwrap();
        drop(f);
        let c = open::<f64>(&p, "h").unwrap();
        assert_eq!(c.done().len(), 2);
        drop(c);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.ends_with("}\n") && text.lines().count() == 3, "{text}");
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn the_format_without_checksums_is_refused_with_a_reason() {
        let p = tmp("v1");
        std::fs::write(
            &p,
            "{\"format\":\"derail-checkpoint-v1\",\"settings_hash\":\"h\"}\n{\"key\":1,\"value\":1.5}\n",
        )
        .unwrap();
        let (line, msg) = corrupt_line(open(&p, "h"));
        assert_eq!(line, 1);
        assert!(msg.contains("checksums"), "{msg}");
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_key_twice_is_accepted_only_with_the_same_value() {
        let p = tmp("dup");
        let same = format!(
            "{}{}{}",
            "{\"format\":\"derail-checkpoint-v2\",\"settings_hash\":\"h\"}\n",
            entry_line("h", &1u32, &1.5f64).unwrap(),
            entry_line("h", &1u32, &1.5f64).unwrap()
        );
        std::fs::write(&p, &same).unwrap();
        assert_eq!(open::<f64>(&p, "h").unwrap().done().len(), 1);
        let differ = same.clone() + &entry_line("h", &1u32, &9.5f64).unwrap();
        std::fs::write(&p, differ).unwrap();
        let (line, msg) = corrupt_line(open(&p, "h"));
        assert_eq!(line, 4);
        assert!(msg.contains("line 2"), "{msg}");
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn the_entry_check_refuses_an_inconsistent_entry_with_its_line() {
        let p = two_entries("check", "h");
        let below_two = |_: &u32, v: &f64| {
            if *v < 2.0 {
                Ok(())
            } else {
                Err(format!("{v} >= 2"))
            }
        };
        let (line, msg) = corrupt_line(Checkpoint::open(&p, "h", &below_two));
        assert_eq!(line, 3);
        assert!(msg.contains("2.5 >= 2"), "{msg}");
        std::fs::remove_file(&p).unwrap();
    }
}
