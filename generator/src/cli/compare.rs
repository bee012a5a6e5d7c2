//! `generator campaign compare`: the sensitivity of the fragility to a campaign's settings.

use super::CliError;
use crate::products::sensitivity;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `generator campaign compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// A campaign output folder (or its fragility.csv) as `LABEL=DIR`; give two or more, the
    /// first is the reference, e.g. `--run "300 km/h=tables/results" --run "150 km/h=out/v150"`.
    #[arg(long = "run", value_name = "LABEL=DIR", required = true)]
    pub runs: Vec<String>,
    /// Output folder for sensitivity.csv, sensitivity.txt and sensitivity.svg.
    #[arg(long, default_value = "out/sensitivity")]
    pub out: PathBuf,
}

/// Splits `LABEL=DIR` (a bare `DIR` is labelled by itself).
fn parse_run(s: &str) -> (String, PathBuf) {
    match s.split_once('=') {
        Some((l, d)) if !l.trim().is_empty() => (l.trim().to_string(), PathBuf::from(d.trim())),
        _ => (s.trim().to_string(), PathBuf::from(s.trim())),
    }
}

/// Runs `generator campaign compare`.
pub fn run(a: CompareArgs) -> Result<(), CliError> {
    let specs: Vec<(String, PathBuf)> = a.runs.iter().map(|s| parse_run(s)).collect();
    let text = sensitivity::compare(&specs, &a.out)?;
    print!("{text}");
    println!(
        "outputs in {} (sensitivity.csv, sensitivity.txt, sensitivity.svg)",
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_run;
    use std::path::PathBuf;

    #[test]
    fn label_and_folder_are_split_at_the_first_equals_sign() {
        assert_eq!(
            parse_run("150 km/h=out/v150"),
            ("150 km/h".to_string(), PathBuf::from("out/v150"))
        );
        assert_eq!(
            parse_run("out/a=b"),
            ("out/a".to_string(), PathBuf::from("b"))
        );
        assert_eq!(
            parse_run("out/x"),
            ("out/x".to_string(), PathBuf::from("out/x"))
        );
    }
}
