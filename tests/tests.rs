//! Integration tests: each runs the real `hrc` binary in a fresh temporary folder.

// Helpers to run the binary and make files.
mod util;

// Global flags, `--help` of every verb, exit codes.
mod cli;
// Pipeline configs: typos, defaults, `hrc config show`.
mod config;
// The artifact store through real processes: ids, verify, killed and concurrent writers.
mod store;
