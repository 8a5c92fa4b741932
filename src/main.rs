//! The `firetwin` command line: a thin shell over the library.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = firetwin::cli::Cli::parse();
    if let Err(e) = firetwin::interrupt::install() {
        eprintln!("firetwin: error: cannot handle SIGINT and SIGTERM: {e}");
        return ExitCode::from(2);
    }
    let result = firetwin::cli::execute(cli);
    // A signal ends the process from its own thread with 130 or 143; an error that its
    // cleanup caused meanwhile is not reported.
    firetwin::interrupt::settle();
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("firetwin: error: {e}");
            ExitCode::from(2)
        }
    }
}
