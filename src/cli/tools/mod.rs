//! Tools: the pipeline config (`config`), the artifact store and its remote (`artifacts`), the
//! synthetic campaign (`synth`), and the hidden helpers tests drive the store with (`debug`). May
//! import `output`.

pub(super) mod artifacts;
pub(super) mod config;
pub(super) mod debug;
pub(super) mod synth;
