//! The `firetwin` command line: the commands of [`cli`] over the library.

// As the library: `!(x > 0.0)` rejects NaN with the out-of-range values; per-joint tables
// index parallel arrays by joint number.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![allow(clippy::needless_range_loop)]

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    if let Err(e) = firetwin::interrupt::install() {
        eprintln!("firetwin: error: cannot handle SIGINT and SIGTERM: {e}");
        return ExitCode::from(2);
    }
    let result = cli::execute(cli);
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
