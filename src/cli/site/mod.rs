//! Setting up a site and its data: the field folder (`init`), the footage verbs through OpenCV
//! (`video`: probe, review, suggest), durations and fits (`ingest`, `fit`). May import `output` and
//! `tools`.

pub(super) mod fit;
pub(super) mod ingest;
pub(super) mod init;
pub(super) mod video;
