//! Studies: every team ranked (`teams`), the policy against the baselines (`compare`), and the
//! report (`report`). May import `output`, `device` and the rooms before it (`tools`, `site`,
//! `plans`).

pub(super) mod compare;
pub(super) mod report;
pub(super) mod teams;
