//! `generator` command-line entry point: parses, runs, prints the error chain.
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = generator::cli::Cli::parse_args(std::env::args_os());
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let e = anyhow::Error::new(e);
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}
