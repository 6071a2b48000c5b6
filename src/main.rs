//! The `hrc` binary: parse arguments, run, map the outcome to an exit code.
//!
//! Everything else lives in the library (`hrc::cli` for the command line).

use std::process::ExitCode;

fn main() -> ExitCode {
    hrc::cli::main()
}
