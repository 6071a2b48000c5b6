//! `hrc-video`: the footage commands (`probe`, `review`, `suggest`), which `hrc` runs here.
//!
//! A separate program so that only it links OpenCV; see `hrc::cli::site::video`.

use std::process::ExitCode;

/// The same allocator as `hrc` (see src/main.rs).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    hrc::cli::footage_main()
}
