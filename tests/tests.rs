//! Integration tests: each runs the real `hrc` binary in a fresh temporary folder.

// The import layers of src/ and the absence of cycles (reads the source, runs nothing).
mod layers;
// Helpers to run the binary and make files.
mod util;

// Global flags, `--help` of every verb, exit codes.
mod cli;
// Pipeline configs: typos, defaults, `hrc config show`.
mod config;
// The artifact store through real processes: ids, verify, killed and concurrent writers.
mod store;
// synth -> ingest -> fit through the binary.
mod pipeline;
// The annotation readers on every genuine sample file (library level).
mod ingest_fixtures;
// The readers on a corpus of malformed files: errors name file and record, nothing panics.
mod ingest_malformed;
// Random bytes and mutated fixtures through every reader.
mod ingest_no_panic;
// Reader edge cases from FORMATS.md, one small file each.
mod ingest_readers;
// `hrc ingest` on tool exports and malformed files.
mod ingest_cli;
// `hrc schedule` and `hrc evaluate`.
mod schedule;
// `hrc train`, policy scheduling, online evaluation, resuming, damaged and mismatched inputs.
mod train;
// The field loop: exports dropped into a field folder, refit, warm start; `hrc init`; messages.
mod field;
// `hrc teams` and `hrc report` on a tiny trained campaign.
mod report;
// A file:// remote store, team-study and comparison shards merged, sweeps.
mod scale;
// `hrc serve` through real HTTP: replay equivalence with `hrc evaluate`, kill -9, refusals.
mod serve;
// The site's HTTP client the serve tests and the load benchmark share.
mod serve_site;
// The inputs the fuzz targets once crashed on, through the same calls (library level).
mod fuzz_regressions;
// Heavy tier (ignored unless `make test-heavy`): the remote store against a local S3 server.
mod heavy_s3;
// `hrc probe`, `hrc suggest`, `hrc review` on videos the tests write with OpenCV.
mod video;
