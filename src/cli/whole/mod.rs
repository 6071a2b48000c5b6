//! The whole pipeline: every stage in order (`run`) and its variants as a job list (`sweep`). May
//! import `output`, `device` and the rooms before it.

pub(super) mod run;
pub(super) mod sweep;
