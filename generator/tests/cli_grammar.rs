//! The command line's one grammar: the previous spellings give the same bytes as the new ones,
//! `--csv PATH` means the same in every command, and every command the docs show parses in the
//! current grammar without a previous spelling.

use std::path::{Path, PathBuf};

use clap::{CommandFactory, Parser};
use generator::cli::Cli;

use crate::common;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the generator crate sits in the workspace")
        .to_path_buf()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cli-grammar-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard output of a run that must succeed.
fn stdout_of(args: &[&str]) -> String {
    let (ok, out, err) = common::generator(args);
    assert!(ok, "{args:?}: {err}");
    assert!(!out.is_empty(), "{args:?} printed nothing");
    out
}

#[test]
fn previous_spellings_print_the_same_bytes_as_the_new_ones() {
    let d = tmp("same");
    let table = workspace_root().join("tables/derailment_fragility.drft");
    let table = table.to_str().unwrap();
    let (old_frames, new_frames) = (d.join("old.bin"), d.join("new.bin"));
    let (old_frames, new_frames) = (old_frames.to_str().unwrap(), new_frames.to_str().unwrap());
    let replay = |cmd: &[&'static str], heartbeat: &'static str, frames: &str| -> String {
        let mut a: Vec<&str> = cmd.to_vec();
        a.extend([
            "suite:5",
            "--bridge-freq",
            "2.9",
            "--pga",
            "4",
            "--table",
            table,
            heartbeat,
            "1",
            "--json",
            "--frames",
        ]);
        a.push(frames);
        stdout_of(&a)
    };
    let old = replay(&["replay"], "--heartbeat-s", old_frames);
    let new = replay(&["device", "replay"], "--heartbeat", new_frames);
    assert_eq!(old, new);
    assert!(old.contains("heartbeat"), "{old}");
    assert_eq!(
        std::fs::read(old_frames).unwrap(),
        std::fs::read(new_frames).unwrap()
    );
    assert_eq!(
        stdout_of(&["decode", old_frames, "--rate", "100"]),
        stdout_of(&["device", "decode", new_frames, "--rate", "100"])
    );
    for (old, new) in [
        (
            &[
                "bridge", "--height", "10,20", "--freq", "3", "--zeta", "0.04", "--csv",
            ][..],
            &[
                "bridge",
                "sdof",
                "--pier-height",
                "10,20",
                "--bridge-freq",
                "3",
                "--bridge-zeta",
                "0.04",
                "--csv",
                "-",
            ][..],
        ),
        (
            &[
                "spectrum",
                "suite:2",
                "--zeta",
                "0.02",
                "--bridge-freq",
                "2",
                "--t-max",
                "1",
            ],
            &[
                "spectrum",
                "suite:2",
                "--spectrum-zeta",
                "0.02",
                "--bridge-freq",
                "2",
                "--t-max",
                "1",
            ],
        ),
        (
            &["modes", "--count", "3"],
            &["vehicle", "modes", "--count", "3"],
        ),
    ] {
        assert_eq!(stdout_of(old), stdout_of(new), "{old:?} vs {new:?}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn csv_path_writes_the_table_that_csv_dash_prints() {
    let d = tmp("csv");
    for cmd in [
        &["ims", "suite:3", "--bridge-freq", "2.9"][..],
        &["bridge", "sdof", "--pier-height", "15,20"],
    ] {
        let file = d.join("t.csv");
        let with = |extra: &[&str]| stdout_of(&[cmd, extra].concat());
        let text = with(&[]);
        let csv = with(&["--csv", "-"]);
        assert!(csv.lines().count() >= 3 && csv.contains(','), "{csv}");
        assert_ne!(text, csv);
        // to a file: the text table still on standard output, the CSV in the file
        assert_eq!(with(&["--csv", file.to_str().unwrap()]), text);
        assert_eq!(std::fs::read_to_string(&file).unwrap(), csv);
        // JSON on standard output and the CSV in a file together
        let json = with(&["--json"]);
        std::fs::remove_file(&file).unwrap();
        assert_eq!(with(&["--json", "--csv", file.to_str().unwrap()]), json);
        assert_eq!(std::fs::read_to_string(&file).unwrap(), csv);
        // both on standard output: a run error naming the options, exit status 1
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_generator"))
            .args([cmd, &["--json", "--csv"]].concat())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("`--json` and `--csv -`"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_noun_without_its_verb_is_a_usage_error_listing_the_verbs() {
    for (noun, verbs) in [
        ("bridge", &["sdof", "modes", "vbi-check"][..]),
        ("vehicle", &["simulate", "sweep", "modes", "hunting"]),
        ("device", &["replay", "decode", "listen"]),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_generator"))
            .arg(noun)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{noun}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for v in verbs {
            assert!(err.contains(v), "{noun}: {v} not listed in {err}");
        }
    }
}

/// Splits a command at spaces outside double quotes (the quotes removed).
fn words(cmd: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for c in cmd.chars() {
        match c {
            '"' => quoted = !quoted,
            ' ' if !quoted => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Every `generator ...` command of a Markdown text: inline code spans and the lines of code
/// blocks (continuation lines joined, comments cut), each as its words after `generator`.
fn documented_commands(text: &str) -> Vec<String> {
    let mut cmds = Vec::new();
    let mut prose = String::new();
    let mut in_block = false;
    let mut pending = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        if !in_block {
            prose.push_str(line);
            prose.push(' ');
            continue;
        }
        pending.push_str(line.trim_end_matches('\\').trim());
        pending.push(' ');
        if line.ends_with('\\') {
            continue;
        }
        let l = std::mem::take(&mut pending);
        let l = l.split(" # ").next().unwrap_or("").trim().to_string();
        if let Some(rest) = l.strip_prefix("generator ") {
            cmds.push(rest.to_string());
        }
    }
    for (k, span) in prose.split('`').enumerate() {
        if k % 2 == 1 {
            if let Some(rest) = span.trim().strip_prefix("generator ") {
                cmds.push(rest.to_string());
            }
        }
    }
    cmds
}

/// The previous spellings a leaf command still accepts: its options' aliases and hidden options.
fn previous_options(mut cmd: &clap::Command, words: &[String]) -> Vec<String> {
    for w in words {
        match cmd.find_subcommand(w) {
            Some(sub) => cmd = sub,
            None => break,
        }
    }
    let mut out = Vec::new();
    for a in cmd.get_arguments() {
        for alias in a.get_all_aliases().unwrap_or_default() {
            out.push(format!("--{alias}"));
        }
        if a.is_hide_set() {
            if let Some(l) = a.get_long() {
                out.push(format!("--{l}"));
            }
        }
    }
    out
}

/// The documented commands of `text` that are not in the current grammar: an unknown
/// subcommand or option, or a previous spelling (the commands are parsed as written, without
/// the rewriting of the previous subcommands). Returns (commands checked, problems).
fn problems(doc: &str, text: &str, tree: &clap::Command) -> (usize, Vec<String>) {
    let mut checked = 0;
    let mut bad = Vec::new();
    for cmd in documented_commands(text) {
        // `[a\|b]` and `[--flag value]` in a table: the first alternative, brackets dropped
        let cmd = cmd.replace(['[', ']'], "");
        let cmd = cmd.split("\\|").next().unwrap_or("").to_string();
        // placeholders (`generator COMMAND`) and diagrams (`generator (std)`) are no commands
        if !cmd.starts_with(|c: char| c.is_ascii_lowercase() || c == '-') {
            continue;
        }
        let w = words(&cmd);
        let mut argv = vec!["generator".to_string()];
        argv.extend(w.iter().cloned());
        if let Err(e) = Cli::try_parse_from(&argv) {
            use clap::error::ErrorKind::*;
            if matches!(e.kind(), InvalidSubcommand | UnknownArgument) {
                bad.push(format!("{doc}: generator {cmd}: {}", e.kind()));
            }
        }
        let previous = previous_options(tree, &w);
        for word in &w {
            let name = word.split('=').next().unwrap_or("");
            if previous.iter().any(|p| p == name) {
                bad.push(format!("{doc}: generator {cmd}: previous spelling {name}"));
            }
        }
        checked += 1;
    }
    (checked, bad)
}

#[test]
fn the_docs_check_finds_previous_spellings() {
    let text = "Run `generator simulate suite:1 --pga 2` or\n\n```sh\ngenerator bridge sdof \\\n  \
                --height 20   # a comment\ngenerator campaign run --damping 0.03\n```\n\
                and `generator vehicle modes --count 3`, `generator COMMAND --help`.";
    let (checked, bad) = problems("t.md", text, &Cli::command());
    assert_eq!(checked, 4, "{bad:?}");
    assert_eq!(bad.len(), 3, "{bad:?}");
    assert!(bad[0].contains("--height"), "{bad:?}");
    assert!(bad[1].contains("--damping"), "{bad:?}");
    assert!(bad[2].contains("simulate"), "{bad:?}");
}

#[test]
fn every_documented_command_is_in_the_current_grammar() {
    let root = workspace_root();
    let mut docs = vec![
        root.join("README.md"),
        root.join("ARCHITECTURE.md"),
        root.join("tables/README.md"),
    ];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        docs.push(e.unwrap().path());
    }
    docs.sort();
    let tree = Cli::command();
    let (mut checked, mut bad) = (0, Vec::new());
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        let (n, b) = problems(&doc.display().to_string(), &text, &tree);
        checked += n;
        bad.extend(b);
    }
    assert!(checked > 60, "only {checked} commands found in the docs");
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
