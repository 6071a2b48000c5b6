//! The sections of the stages that live in `pipeline` (`[schedule]`, `[teams]`, `[report]`):
//! plain data with their defaults, here so that `config` needs nothing above it. Their
//! checks and conversions are `impl` blocks beside the stage that runs them.

use serde::{Deserialize, Serialize};

use crate::sched::search::solve::DEFAULT_JUDGE;

/// `[schedule]`: how `hrc run` plans the pipeline's case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScheduleConfig {
    /// fifo, spt, lpt, mor, mwkr, eft, ga, exact, policy or robust (default ga).
    pub method: String,
    /// Evaluation (GA) or node (exact) budget; a count, not a time, so the artifact is the same
    /// on every machine (default 200000).
    pub budget: u64,
    /// Seed of the GA and of policy sampling (default 0).
    pub seed: u64,
    /// With method `policy`: the best of this many sampled plans, or greedy when 0 (default 16).
    pub samples: usize,
    /// With samples: judge the plans by their mean makespan executed under this many SVTNN
    /// realizations of their own, not by their planned one (0: planned); with method
    /// `robust`, the realizations it scores plans under (default 100,
    /// `sched::search::solve::DEFAULT_JUDGE`). Left out of the serialized config when 0, so the ids
    /// of plans chosen by planned makespan stay what they were.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub judge: usize,
}

impl Default for ScheduleConfig {
    fn default() -> Self {
        ScheduleConfig {
            method: "ga".into(),
            budget: 200_000,
            seed: 0,
            samples: 16,
            judge: DEFAULT_JUDGE,
        }
    }
}

/// `[teams]`: what the study enumerates and how it evaluates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeamsConfig {
    /// Team sizes (executors per team).
    pub sizes: Vec<u32>,
    /// Planning methods; the first ranks the teams (default policy, ga, mwkr).
    pub methods: Vec<String>,
    /// Monte Carlo realizations per plan.
    pub realizations: usize,
    /// Seed of planning (GA, policy sampling) and of the realizations.
    pub seed: u64,
    /// GA evaluation budget per team.
    pub ga_budget: u64,
    /// Policy plans: the best of this many samples, or greedy when 0.
    pub samples: usize,
    /// Skip teams whose expected-makespan lower bound reaches the best E[C] of their size.
    pub prune: bool,
    /// Policy plans: the best of the samples by mean makespan under this many realizations of
    /// their own (0: by planned makespan; default 100, as `[schedule] judge`). Left out of the
    /// serialized config when 0.
    #[serde(skip_serializing_if = "crate::elide::default")]
    pub judge: usize,
}

impl Default for TeamsConfig {
    fn default() -> Self {
        TeamsConfig {
            sizes: vec![5, 8, 10],
            methods: vec!["policy".into(), "ga".into(), "mwkr".into()],
            realizations: 1000,
            seed: 0,
            ga_budget: 20_000,
            samples: 16,
            prune: true,
            judge: DEFAULT_JUDGE,
        }
    }
}

/// `[report]`: how the comparisons are run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportConfig {
    /// Realizations per plan and source.
    pub realizations: usize,
    /// Seed of the GA, the policy's sampling and the realizations.
    pub seed: u64,
    /// Policy plans: best of this many samples.
    pub samples: usize,
    /// GA evaluation budget (point estimates).
    pub ga_budget: u64,
    /// The teams the robustness, ablation and online sections are run on.
    pub cases: Vec<String>,
    /// Draws of what is not yet known that the anchored online dispatching judges each
    /// deviation from the fixed plan under (0: at expected durations).
    pub anchor_draws: usize,
    /// The split task model's section compares the same plans on the pipeline's mesh with
    /// transport, marking and both bar placings split into this many batches each (`[task]
    /// transport_batches` etc.), where the work can be shared and a plan can change the
    /// spread; 1 leaves the section out.
    pub split_batches: u32,
    /// Realizations the policy's best of `samples` is judged under by its mean makespan
    /// (as `[schedule] judge`; 0: by planned makespan), and the SAA searches of `budgets`
    /// score plans under.
    pub judge: usize,
    /// Wall-clock seconds at which sections 5 and 8 also run the point GA, the SAA GA without
    /// policy seeds and the policy-seeded robust search, each given the same time, on every
    /// case (empty: none). Each budget costs three times its seconds per case and model.
    pub budgets: Vec<f64>,
}

impl Default for ReportConfig {
    fn default() -> Self {
        ReportConfig {
            realizations: 2000,
            seed: 0,
            samples: 16,
            ga_budget: 100_000,
            cases: crate::sched::model::team::PAPER_TEAMS
                .iter()
                .map(|(_, t)| t.to_string())
                .collect(),
            anchor_draws: 32,
            split_batches: 3,
            judge: crate::sched::search::solve::DEFAULT_JUDGE,
            budgets: vec![1.0, 10.0, 60.0],
        }
    }
}
