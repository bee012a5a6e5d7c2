//! Durable, append-only checkpoint of finished campaign work.
//!
//! One JSON object per line. The first line is a header naming the format and the hash of
//! the campaign settings and inputs; every further line is one finished unit of work
//! (`{"key": .., "value": ..}`), written with a single `write_all` followed by `sync_data`, so a
//! kill can leave at most one partial last line. On resume the file is read, a partial last
//! line (no trailing newline, or not valid JSON) is cut off, and the finished keys are
//! returned; a header with other settings is refused rather than mixed in.

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// Format tag of the header line.
pub const FORMAT: &str = "derail-checkpoint-v1";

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
    /// A line in the middle of the file is not valid.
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

#[derive(Serialize, Deserialize)]
struct Entry<K, V> {
    key: K,
    value: V,
}

/// An open checkpoint: the finished entries and an append handle.
pub struct Checkpoint<K, V> {
    path: PathBuf,
    file: File,
    done: BTreeMap<K, V>,
}

impl<K, V> Checkpoint<K, V>
where
    K: Ord + Clone + Serialize + DeserializeOwned,
    V: Clone + Serialize + DeserializeOwned,
{
    /// Open (or create) the checkpoint at `path` for a campaign whose settings hash to
    /// `settings_hash`, returning the entries already finished.
    pub fn open(path: &Path, settings_hash: &str) -> Result<Self, CheckpointError> {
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
        let mut done = BTreeMap::new();
        let mut valid_len: u64 = 0;
        {
            let mut reader = BufReader::new(&file);
            let mut line = String::new();
            let mut n = 0usize;
            let mut lines: Vec<(usize, String, u64)> = Vec::new();
            loop {
                line.clear();
                let read = reader.read_line(&mut line).map_err(io)?;
                if read == 0 {
                    break;
                }
                n += 1;
                lines.push((n, line.clone(), read as u64));
            }
            let last = lines.len();
            for (i, (no, text, len)) in lines.into_iter().enumerate() {
                let is_last = i + 1 == last;
                let complete = text.ends_with('\n');
                if no == 1 {
                    let h: Result<Header, _> = serde_json::from_str(text.trim_end());
                    match h {
                        Ok(h) if complete && h.format == FORMAT => {
                            if h.settings_hash != settings_hash {
                                return Err(CheckpointError::Mismatch {
                                    path: path.to_path_buf(),
                                    found: h.settings_hash,
                                    expected: settings_hash.to_string(),
                                });
                            }
                        }
                        _ if is_last => break, // header itself torn: start afresh
                        _ => {
                            return Err(CheckpointError::Corrupt {
                                path: path.to_path_buf(),
                                line: no,
                                message: "not a checkpoint header".into(),
                            })
                        }
                    }
                    valid_len += len;
                    continue;
                }
                let e: Result<Entry<K, V>, _> = serde_json::from_str(text.trim_end());
                match e {
                    Ok(e) if complete => {
                        done.insert(e.key, e.value);
                        valid_len += len;
                    }
                    _ if is_last => break, // torn last write: dropped, redone on resume
                    Err(err) => {
                        return Err(CheckpointError::Corrupt {
                            path: path.to_path_buf(),
                            line: no,
                            message: err.to_string(),
                        })
                    }
                    Ok(_) => unreachable!("only the last line can lack its newline"),
                }
            }
        }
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
        let mut s = serde_json::to_string(&Entry {
            key: key.clone(),
            value: value.clone(),
        })
        .map_err(|e| CheckpointError::Corrupt {
            path: self.path.clone(),
            line: 0,
            message: e.to_string(),
        })?;
        s.push('\n');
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
/// shards). The header must carry `settings_hash`.
pub fn read_entries<K, V>(
    path: &Path,
    settings_hash: &str,
) -> Result<BTreeMap<K, V>, CheckpointError>
where
    K: Ord + Clone + Serialize + DeserializeOwned,
    V: Clone + Serialize + DeserializeOwned,
{
    let text = std::fs::read_to_string(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut out = BTreeMap::new();
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if !line.ends_with('\n') {
            break; // torn last line
        }
        let corrupt = |message: String| CheckpointError::Corrupt {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        if i == 0 {
            let h: Header =
                serde_json::from_str(line.trim_end()).map_err(|e| corrupt(e.to_string()))?;
            if h.format != FORMAT {
                return Err(corrupt(format!("unknown format {}", h.format)));
            }
            if h.settings_hash != settings_hash {
                return Err(CheckpointError::Mismatch {
                    path: path.to_path_buf(),
                    found: h.settings_hash,
                    expected: settings_hash.to_string(),
                });
            }
            continue;
        }
        let e: Entry<K, V> =
            serde_json::from_str(line.trim_end()).map_err(|e| corrupt(e.to_string()))?;
        out.insert(e.key, e.value);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ckpt-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_file(&d);
        d
    }

    #[test]
    fn resumes_with_finished_entries_and_drops_a_torn_line() {
        let p = tmp("torn");
        {
            let mut c: Checkpoint<(u32, u32), f64> = Checkpoint::open(&p, "abc").unwrap();
            c.append((0, 1), 0.25).unwrap();
            c.append((1, 0), 1.0 / 3.0).unwrap();
        }
        // simulate a kill in the middle of a write
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"{\"key\":[2,2],\"va").unwrap();
        drop(f);
        let mut c: Checkpoint<(u32, u32), f64> = Checkpoint::open(&p, "abc").unwrap();
        assert_eq!(c.done().len(), 2);
        assert_eq!(c.done()[&(1, 0)], 1.0 / 3.0, "f64 must round-trip exactly");
        c.append((2, 2), 7.5).unwrap();
        drop(c);
        let all: BTreeMap<(u32, u32), f64> = read_entries(&p, "abc").unwrap();
        assert_eq!(all.len(), 3);
        assert_eq!(all[&(2, 2)], 7.5);
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_is_open_and_nothing_is_lost() {
        let p = tmp("locked");
        let mut a: Checkpoint<u32, f64> = Checkpoint::open(&p, "h").unwrap();
        a.append(1, 1.5).unwrap();
        // a second campaign on the same folder (here: a second open file, as another process
        // would have) must not truncate or interleave with the first
        match Checkpoint::<u32, f64>::open(&p, "h") {
            Err(CheckpointError::Locked { path }) => assert_eq!(path, p),
            Err(e) => panic!("expected Locked, got {e}"),
            Ok(_) => panic!("a second writer was let in"),
        }
        a.append(2, 2.5).unwrap();
        drop(a);
        // the lock ends with the first; everything it wrote is there
        let b: Checkpoint<u32, f64> = Checkpoint::open(&p, "h").unwrap();
        assert_eq!(b.done().len(), 2);
        assert_eq!(b.done()[&2], 2.5);
        drop(b);
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn refuses_another_campaign_and_corruption() {
        let p = tmp("mismatch");
        {
            let mut c: Checkpoint<u32, f64> = Checkpoint::open(&p, "one").unwrap();
            c.append(1, 1.0).unwrap();
            c.append(2, 2.0).unwrap();
        }
        assert!(matches!(
            Checkpoint::<u32, f64>::open(&p, "two"),
            Err(CheckpointError::Mismatch { .. })
        ));
        // corrupt a middle line
        let text = std::fs::read_to_string(&p)
            .unwrap()
            .replace("\"key\":1", "\"kex\":1");
        std::fs::write(&p, text).unwrap();
        match Checkpoint::<u32, f64>::open(&p, "one") {
            Err(CheckpointError::Corrupt { line: 2, .. }) => {}
            other => panic!("expected corruption at line 2, got {:?}", other.err()),
        }
        std::fs::remove_file(&p).unwrap();
    }
}
