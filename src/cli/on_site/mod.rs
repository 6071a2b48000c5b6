//! On site: `hrc serve`, its flags and its `[serve]` config file. May import `output`, `device` and
//! the rooms before it.

pub(super) mod serve;
