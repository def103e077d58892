//! `sasra`: the command line over the library crates. Arguments are parsed by clap into raw
//! form here, validated into typed options by each command, and every error is printed once
//! with its chain.

/// `println!` that does not panic when stdout is closed (`sasra ... | head`): a status line
/// nobody reads is not an error.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

mod args;
mod cmd;
mod picture;
mod plot;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    sasra_model::backend::tune_allocator();
    let cli = args::Cli::parse();
    match cmd::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let mut said = err.to_string();
            eprintln!("error: {said}");
            for cause in err.chain().skip(1) {
                // Errors that print their source (`{path}: {source}`) would say it twice.
                let cause = cause.to_string();
                if !said.contains(&cause) {
                    eprintln!("  caused by: {cause}");
                    said = cause;
                }
            }
            ExitCode::FAILURE
        }
    }
}
