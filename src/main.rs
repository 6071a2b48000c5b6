//! The `hrc` binary: parse arguments, run, map the outcome to an exit code.
//!
//! Everything else lives in the library (`hrc::cli` for the command line).

use std::process::ExitCode;

fn main() -> ExitCode {
    hrc::cli::main()
}

/// mimalloc instead of the system allocator: it keeps and reuses the memory of one stage's
/// large tables for the next instead of returning it to the kernel and faulting it in again,
/// which made ingesting a million segments 25-35% faster.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
