//! The previous, flat command line, accepted for one more release: its subcommands are
//! rewritten into the noun-verb grammar before clap parses (they appear in no help text), and
//! its option spellings are hidden clap aliases of the new ones, declared with each option.

use std::ffi::OsString;

/// The previous top-level subcommands that are now a verb of a noun.
const MOVED: &[(&str, [&str; 2])] = &[
    ("simulate", ["vehicle", "simulate"]),
    ("sweep", ["vehicle", "sweep"]),
    ("modes", ["vehicle", "modes"]),
    ("hunting", ["vehicle", "hunting"]),
    ("bridge-modes", ["bridge", "modes"]),
    ("vbi-check", ["bridge", "vbi-check"]),
    ("merge", ["campaign", "merge"]),
    ("verify", ["campaign", "verify"]),
    ("compare", ["campaign", "compare"]),
    ("replot", ["campaign", "replot"]),
    ("replay", ["device", "replay"]),
    ("decode", ["device", "decode"]),
    ("listen", ["device", "listen"]),
];

/// Whether `arg` asks for help rather than being the previous command's first option.
fn is_help(arg: &str) -> bool {
    matches!(arg, "-h" | "--help")
}

/// The command line (program name first) in the current grammar: a previous top-level
/// subcommand becomes its noun and verb, `campaign` followed by an option (or by nothing)
/// becomes `campaign run`, and `bridge` followed by an option becomes `bridge sdof`.
/// Anything else is returned unchanged.
pub fn upgrade(mut args: Vec<OsString>) -> Vec<OsString> {
    let Some(first) = args.get(1).and_then(|a| a.to_str()).map(str::to_owned) else {
        return args;
    };
    let next = args.get(2).and_then(|a| a.to_str());
    let starts_option = |n: Option<&str>| n.is_some_and(|n| n.starts_with('-') && !is_help(n));
    if let Some((_, new)) = MOVED.iter().find(|(old, _)| *old == first) {
        args.splice(1..2, new.iter().map(OsString::from));
    } else if first == "campaign" && (next.is_none() || starts_option(next)) {
        args.insert(2, "run".into());
    } else if first == "bridge" && starts_option(next) {
        args.insert(2, "sdof".into());
    }
    args
}

#[cfg(test)]
mod tests {
    use super::upgrade;
    use std::ffi::OsString;

    fn up(args: &[&str]) -> Vec<String> {
        let v: Vec<OsString> = args.iter().map(OsString::from).collect();
        upgrade(v)
            .into_iter()
            .map(|a| a.into_string().unwrap())
            .collect()
    }

    #[test]
    fn previous_subcommands_become_noun_and_verb() {
        assert_eq!(
            up(&["g", "simulate", "suite:1", "--pga", "2"]),
            ["g", "vehicle", "simulate", "suite:1", "--pga", "2"]
        );
        assert_eq!(up(&["g", "bridge-modes"]), ["g", "bridge", "modes"]);
        assert_eq!(up(&["g", "replay", "x"]), ["g", "device", "replay", "x"]);
        assert_eq!(
            up(&["g", "merge", "--out", "o"]),
            ["g", "campaign", "merge", "--out", "o"]
        );
        assert_eq!(up(&["g", "campaign"]), ["g", "campaign", "run"]);
        assert_eq!(
            up(&["g", "campaign", "--max-records", "2"]),
            ["g", "campaign", "run", "--max-records", "2"]
        );
        assert_eq!(
            up(&["g", "bridge", "--height", "20"]),
            ["g", "bridge", "sdof", "--height", "20"]
        );
    }

    #[test]
    fn the_current_grammar_and_help_are_left_alone() {
        for args in [
            &["g", "campaign", "run", "--max-records", "2"][..],
            &["g", "campaign", "--help"],
            &["g", "bridge", "sdof", "--pier-height", "20"],
            &["g", "bridge"],
            &["g", "bridge", "-h"],
            &["g", "vehicle", "modes"],
            &["g", "ims", "suite:1"],
            &["g", "--version"],
            &["g"],
        ] {
            assert_eq!(up(args), args, "{args:?}");
        }
    }
}
