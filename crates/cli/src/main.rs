//! `sasra`: the command line over the library crates. Arguments are parsed by clap into raw
//! form here, validated into typed options by each command, and every error is printed once
//! with its chain.

mod args;
mod cmd;
mod picture;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match cmd::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}
