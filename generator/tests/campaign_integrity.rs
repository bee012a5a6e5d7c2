//! Campaign integrity beyond syntax: an edited checkpoint line is refused on resume naming the
//! file and the line; an inconsistent IDA entry is refused even with a recomputed checksum;
//! a complete line that is not UTF-8 is an error naming it, a torn final line is dropped with
//! a notice and redone; a merge of shards that disagree on a pair is refused.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A campaign of 2 built-in records at one bridge frequency, cut to 6 s, on a coarse grid
/// (both derail at 12 m/s2, a few seconds).
const ARGS: &[&str] = &[
    "campaign",
    "run",
    "--max-records",
    "2",
    "--bridge-freq",
    "1",
    "--max-duration",
    "6",
    "--pga-start",
    "4",
    "--pga-step",
    "4",
    "--pga-cap",
    "40",
    "--stride",
    "2",
    "--bootstrap",
    "0",
    "--threads",
    "1",
    "--no-progress",
];

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("integrity-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_generator"))
        .args(args)
        .output()
        .expect("generator runs");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    (out.status.code(), err)
}

fn campaign(out: &Path) -> (Option<i32>, String) {
    let mut a: Vec<&str> = ARGS.to_vec();
    a.extend(["--out", out.to_str().unwrap()]);
    run(&a)
}

fn checkpoint(d: &Path) -> PathBuf {
    d.join("checkpoint.jsonl")
}

fn lines(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

fn write_lines(p: &Path, l: &[String]) {
    std::fs::write(p, l.join("\n") + "\n").unwrap();
}

/// Replaces the number after `field` in an entry line with `new`.
fn set_number(line: &str, field: &str, new: &str) -> String {
    let i = line
        .find(field)
        .unwrap_or_else(|| panic!("{field} in {line}"))
        + field.len();
    let end = i + line[i..].find([',', ']', '}']).unwrap();
    assert_ne!(&line[i..end], new, "the edit must change the value");
    format!("{}{new}{}", &line[..i], &line[end..])
}

/// The line with its checksum recomputed as the generator computes it (what a careful forger
/// would do): SHA-256 of the settings hash, a newline and the `{"key":..,"value":..}` text.
fn rechecksum(line: &str, settings_hash: &str) -> String {
    let i = line.find(",\"sha256\":\"").expect("checksum field");
    let body = format!("{}}}", &line[..i]);
    let mut h = Sha256::new();
    h.update(settings_hash.as_bytes());
    h.update(b"\n");
    h.update(body.as_bytes());
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    format!("{},\"sha256\":\"{hex}\"}}", &line[..i])
}

fn settings_hash(d: &Path) -> String {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("campaign.json")).unwrap()).unwrap();
    v["settings_hash"].as_str().unwrap().to_string()
}

fn copy_shard(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for f in ["campaign.json", "checkpoint.jsonl"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
}

#[test]
fn edited_checkpoints_are_refused_on_resume_naming_file_and_line() {
    let a = dir("resume");
    let (code, err) = campaign(&a);
    assert_eq!(code, Some(0), "{err}");
    let ck = checkpoint(&a);
    let original = lines(&ck);
    assert_eq!(original.len(), 3, "header and two pairs: {original:?}");
    let pairs = std::fs::read_to_string(a.join("pairs.csv")).unwrap();

    // an edited critical PGA in a line that is still valid JSON
    let mut l = original.clone();
    // (to a grid value other than the one the line holds)
    let edited = if l[2].contains("\"critical_pga\":16.0") {
        "15.0"
    } else {
        "16.0"
    };
    l[2] = set_number(&l[2], "\"critical_pga\":", edited);
    write_lines(&ck, &l);
    let (code, err) = campaign(&a);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("checkpoint.jsonl line 3") && err.contains("checksum"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(a.join("pairs.csv")).unwrap(),
        pairs,
        "a refused resume must not rewrite the outputs"
    );

    // the same edit with the checksum recomputed: the IDA entry is inconsistent
    l[2] = rechecksum(&l[2], &settings_hash(&a));
    write_lines(&ck, &l);
    let (code, err) = campaign(&a);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("checkpoint.jsonl line 3") && err.contains("inconsistent entry"),
        "{err}"
    );

    // a complete last line that is not UTF-8
    let mut bytes = (original.join("\n") + "\n").into_bytes();
    bytes.extend_from_slice(b"{\"key\":{\"record\":1,\"freq\":0},\xff}\n");
    std::fs::write(&ck, &bytes).unwrap();
    let (code, err) = campaign(&a);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("checkpoint.jsonl line 4") && err.contains("UTF-8"),
        "{err}"
    );

    // an interrupted final line (no newline, not UTF-8 either): dropped with a notice, redone
    let mut bytes = (original[..2].join("\n") + "\n").into_bytes();
    bytes.extend_from_slice(&original[2].as_bytes()[..40]);
    bytes.push(0xff);
    std::fs::write(&ck, &bytes).unwrap();
    let (code, err) = campaign(&a);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("line 3") && err.contains("dropped"),
        "no notice: {err}"
    );
    assert_eq!(lines(&ck), original, "the pair redone gives the same line");
    assert_eq!(std::fs::read_to_string(a.join("pairs.csv")).unwrap(), pairs);
}

#[test]
fn a_merge_of_shards_that_disagree_on_a_pair_is_refused() {
    let a = dir("merge-a");
    let (code, err) = campaign(&a);
    assert_eq!(code, Some(0), "{err}");
    let b = dir("merge-b");
    copy_shard(&a, &b);
    let m = dir("merge-out");
    let (ms, bs) = (m.to_str().unwrap(), b.to_str().unwrap());
    // identical duplicates are one campaign's pairs twice: accepted, same outputs
    let (code, err) = run(&["campaign", "merge", "--out", ms, a.to_str().unwrap(), bs]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        std::fs::read(m.join("pairs.csv")).unwrap(),
        std::fs::read(a.join("pairs.csv")).unwrap()
    );
    // shard b claims pair 1 with another (self-consistent, checksummed) result
    let ck = checkpoint(&b);
    let mut l = lines(&ck);
    l[1] = rechecksum(
        &set_number(&l[1], "\"unit_ims\":[", "1.5"),
        &settings_hash(&b),
    );
    write_lines(&ck, &l);
    let (code, err) = run(&["campaign", "merge", "--out", ms, a.to_str().unwrap(), bs]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("record 1 at 1 Hz") && err.contains("different results"),
        "{err}"
    );
    assert!(err.contains("merge-a") && err.contains("merge-b"), "{err}");
}
