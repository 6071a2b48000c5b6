//! The policy and its plans: training (`train`), planning and evaluating a schedule (`schedule`:
//! `hrc schedule`, `hrc evaluate`), and exports (`export`). May import `output`, `device` and the
//! rooms before it (`tools`, `site`).

pub(super) mod export;
pub(super) mod schedule;
pub(super) mod train;
