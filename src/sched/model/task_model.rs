//! The N×M rebar mesh task model: subtasks by location with unit counts, and their precedence DAG.
//!
//! A mesh has `main_bars` (N) load-bearing bars crossed by `distribution_bars` (M) bars, hence N×M
//! intersections: 4 corners, edges of M−2 (top, bottom) and N−2 (right, left) intersections, and
//! M−2 middle columns of N−2 intersections each. For the paper's 5×5 case (§2.1, Table 1) this gives
//! S11+S12, S21, S31, S41, S51, S61–S64, S71–S74 (3 ties each) and S81–S83 (3 ties each): 25 ties.
//!
//! Precedence is data (`MeshConfig::precedence`), not code: type-level rules, each either for all
//! pairs of tasks of the two types or only for pairs that touch the same corner ("adjacent", which is
//! how "edges after their two corners" is written). The result is a petgraph DAG checked for cycles.
//! Durations and executors are left to `executor`, `durations` and `instance`.

use crate::domain::Subtask;
use petgraph::algo::toposort;
use petgraph::graph::{DiGraph, NodeIndex};
use serde::{Deserialize, Serialize};

/// Error in a mesh configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TaskModelError {
    /// A size parameter is out of range.
    #[error("mesh config field '{field}': expected {expected}, found {found}")]
    BadParameter {
        /// The config field.
        field: &'static str,
        /// What is allowed.
        expected: &'static str,
        /// The value given.
        found: u32,
    },
    /// A precedence rule names no known subtask type.
    #[error("precedence rule {rule} ('{field}'): unknown subtask '{found}', expected a canonical id such as tie_corner or a T-code T1..T8")]
    UnknownSubtask {
        /// Index of the rule in `precedence` (0-based).
        rule: usize,
        /// `first` or `then`.
        field: &'static str,
        /// The text found.
        found: String,
    },
    /// The rules make a cycle.
    #[error("precedence rules make a cycle through task {task}: the task graph must be acyclic")]
    Cycle {
        /// A task on the cycle.
        task: String,
    },
}

/// Which task pairs of the two types a rule links.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RuleScope {
    /// Every task of type `first` precedes every task of type `then`.
    #[default]
    All,
    /// Only tasks touching a common mesh corner (an edge touches its two end corners).
    Adjacent,
}

/// One type-level precedence rule: tasks of `first` finish before tasks of `then` start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrecedenceRule {
    /// Predecessor subtask type (canonical id or T-code).
    pub first: String,
    /// Successor subtask type (canonical id or T-code).
    pub then: String,
    /// Which pairs are linked; default `all`.
    #[serde(default)]
    pub scope: RuleScope,
}

impl PrecedenceRule {
    fn new(first: Subtask, then: Subtask, scope: RuleScope) -> Self {
        PrecedenceRule {
            first: first.id().into(),
            then: then.id().into(),
            scope,
        }
    }
}

/// The paper's assembly order (§2.1, Figure 3): supports and transport first, marking after
/// transport, main bars after supports and marking, distribution after main bars, corners after
/// distribution, edges after their two corners, middles after the corners.
pub fn default_precedence() -> Vec<PrecedenceRule> {
    use RuleScope::*;
    use Subtask::*;
    vec![
        PrecedenceRule::new(TransportRebar, MarkRebar, All),
        PrecedenceRule::new(PlaceSupports, PlaceMainBars, All),
        PrecedenceRule::new(MarkRebar, PlaceMainBars, All),
        PrecedenceRule::new(PlaceMainBars, PlaceDistributionBars, All),
        PrecedenceRule::new(PlaceDistributionBars, TieCorner, All),
        PrecedenceRule::new(TieCorner, TieEdge, Adjacent),
        PrecedenceRule::new(TieCorner, TieMiddle, All),
    ]
}

fn d_bars() -> u32 {
    5
}
fn d_supports() -> u32 {
    2
}
fn d_marks() -> u32 {
    2
}
fn d_one() -> u32 {
    1
}
/// Mesh configuration. Every field has a default; the defaults give the paper's 5×5 case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshConfig {
    /// N, number of load-bearing main bars (default 5, at least 2).
    #[serde(default = "d_bars")]
    pub main_bars: u32,
    /// M, number of distribution bars (default 5, at least 2).
    #[serde(default = "d_bars")]
    pub distribution_bars: u32,
    /// Number of support lines, one subtask each (default 2: left and right).
    #[serde(default = "d_supports")]
    pub supports: u32,
    /// Chairs per support line, its unit count (default: one under each main bar, N).
    #[serde(default)]
    pub chairs_per_support: Option<u32>,
    /// Spacing marks per bar line, so marking has marks × (N + M) units (default 2, calibration §7.1).
    #[serde(default = "d_marks")]
    pub marks_per_bar: u32,
    /// Subtasks per edge (finer granularity; default 1).
    #[serde(default = "d_one")]
    pub edge_segments: u32,
    /// Subtasks per middle column (finer granularity; default 1).
    #[serde(default = "d_one")]
    pub middle_segments: u32,
    /// Batches rebar transport is split into, of nearly equal bar counts (default 1: one task,
    /// as Table 1), so several executors can share it.
    #[serde(default = "d_one", skip_serializing_if = "crate::elide::one")]
    pub transport_batches: u32,
    /// Batches marking is split into (default 1).
    #[serde(default = "d_one", skip_serializing_if = "crate::elide::one")]
    pub marking_batches: u32,
    /// Batches main-bar placing is split into (default 1).
    #[serde(default = "d_one", skip_serializing_if = "crate::elide::one")]
    pub main_bar_batches: u32,
    /// Batches distribution-bar placing is split into (default 1).
    #[serde(default = "d_one", skip_serializing_if = "crate::elide::one")]
    pub distribution_bar_batches: u32,
    /// Type-level precedence rules (default `default_precedence()`).
    #[serde(default = "default_precedence")]
    pub precedence: Vec<PrecedenceRule>,
}

impl Default for MeshConfig {
    fn default() -> Self {
        MeshConfig {
            main_bars: d_bars(),
            distribution_bars: d_bars(),
            supports: d_supports(),
            chairs_per_support: None,
            marks_per_bar: d_marks(),
            edge_segments: d_one(),
            middle_segments: d_one(),
            transport_batches: d_one(),
            marking_batches: d_one(),
            main_bar_batches: d_one(),
            distribution_bar_batches: d_one(),
            precedence: default_precedence(),
        }
    }
}

impl MeshConfig {
    /// A square n×n mesh with the other fields at their defaults.
    pub fn square(n: u32) -> Self {
        MeshConfig {
            main_bars: n,
            distribution_bars: n,
            ..Self::default()
        }
    }

    /// The same mesh with transport, marking and both bar placings split into `b` batches each.
    pub fn batched(self, b: u32) -> Self {
        MeshConfig {
            transport_batches: b,
            marking_batches: b,
            main_bar_batches: b,
            distribution_bar_batches: b,
            ..self
        }
    }
}

/// One subtask of the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Paper-style id such as `S61` (segments get a suffix: `S71.2`).
    pub id: String,
    /// Subtask type.
    pub subtask: Subtask,
    /// Unit count: chairs, bars, marks or intersections.
    pub units: u32,
    /// Work zone, used by the optional safety rule.
    pub zone: String,
    /// Mesh corners (1–4, clockwise from top-left) this task touches, for `RuleScope::Adjacent`.
    pub corners: Vec<u8>,
    /// Ids of the direct predecessors.
    pub predecessors: Vec<String>,
}

/// The generated task model: tasks and their precedence DAG (node weight = index into `tasks`).
#[derive(Clone, Debug)]
pub struct TaskModel {
    /// Tasks in Table 1 order.
    pub tasks: Vec<Task>,
    /// Precedence DAG; an edge u → v means u finishes before v starts.
    pub graph: DiGraph<usize, ()>,
}

impl TaskModel {
    /// Generates the mesh's tasks and checks the precedence rules.
    pub fn generate(cfg: &MeshConfig) -> Result<TaskModel, TaskModelError> {
        check_sizes(cfg)?;
        let rules = resolve_rules(&cfg.precedence)?;
        let mut tasks = locate_tasks(cfg);
        let graph = link(&mut tasks, &rules)?;
        Ok(TaskModel { tasks, graph })
    }

    /// Total intersections tied (corners + edges + middles).
    pub fn ties(&self) -> u32 {
        let tie = [Subtask::TieCorner, Subtask::TieEdge, Subtask::TieMiddle];
        self.tasks
            .iter()
            .filter(|t| tie.contains(&t.subtask))
            .map(|t| t.units)
            .sum()
    }
}

fn check_sizes(cfg: &MeshConfig) -> Result<(), TaskModelError> {
    let at_least = |field, min: u32, found: u32, expected| {
        if found < min {
            Err(TaskModelError::BadParameter {
                field,
                expected,
                found,
            })
        } else {
            Ok(())
        }
    };
    at_least("main_bars", 2, cfg.main_bars, "at least 2")?;
    at_least("distribution_bars", 2, cfg.distribution_bars, "at least 2")?;
    at_least("supports", 1, cfg.supports, "at least 1")?;
    at_least("edge_segments", 1, cfg.edge_segments, "at least 1")?;
    at_least("middle_segments", 1, cfg.middle_segments, "at least 1")?;
    at_least("transport_batches", 1, cfg.transport_batches, "at least 1")?;
    at_least("marking_batches", 1, cfg.marking_batches, "at least 1")?;
    at_least("main_bar_batches", 1, cfg.main_bar_batches, "at least 1")?;
    at_least(
        "distribution_bar_batches",
        1,
        cfg.distribution_bar_batches,
        "at least 1",
    )?;
    at_least(
        "chairs_per_support",
        1,
        cfg.chairs_per_support.unwrap_or(1),
        "at least 1",
    )?;
    // A thousand bars a side or a hundred thousand subtasks is far beyond any slab; the caps keep
    // generation and the solvers bounded on hostile configs.
    if cfg.main_bars > 1_000 || cfg.distribution_bars > 1_000 {
        let found = cfg.main_bars.max(cfg.distribution_bars);
        return Err(TaskModelError::BadParameter {
            field: "main_bars/distribution_bars",
            expected: "at most 1000",
            found,
        });
    }
    let (n, m) = (u64::from(cfg.main_bars), u64::from(cfg.distribution_bars));
    let edges = 2 * (u64::from(cfg.edge_segments).min(n) + u64::from(cfg.edge_segments).min(m));
    let middles = (m - 2) * u64::from(cfg.middle_segments).min(n);
    let batches = [
        cfg.transport_batches,
        cfg.marking_batches,
        cfg.main_bar_batches,
        cfg.distribution_bar_batches,
    ]
    .iter()
    .map(|&b| u64::from(b).min(n + m))
    .sum::<u64>();
    let total = u64::from(cfg.supports) + 3 + batches + edges + middles;
    if total > MAX_TASKS {
        let found = u32::try_from(total).unwrap_or(u32::MAX);
        let field = "supports/edge_segments/middle_segments";
        return Err(TaskModelError::BadParameter {
            field,
            expected: "at most 100000 subtasks in all",
            found,
        });
    }
    Ok(())
}

type Rule = (Subtask, Subtask, RuleScope);

/// Most subtasks a mesh may have.
const MAX_TASKS: u64 = 100_000;

fn resolve_rules(rules: &[PrecedenceRule]) -> Result<Vec<Rule>, TaskModelError> {
    let parse = |rule, field, s: &str| {
        s.parse::<Subtask>()
            .map_err(|_| TaskModelError::UnknownSubtask {
                rule,
                field,
                found: s.to_string(),
            })
    };
    rules
        .iter()
        .enumerate()
        .map(|(k, r)| {
            Ok((
                parse(k, "first", &r.first)?,
                parse(k, "then", &r.then)?,
                r.scope,
            ))
        })
        .collect()
}

/// Splits `units` into `parts` nearly equal non-empty pieces.
fn split(units: u32, parts: u32) -> Vec<u32> {
    let parts = parts.min(units).max(1);
    (0..parts)
        .map(|k| units / parts + u32::from(k < units % parts))
        .filter(|&u| u > 0)
        .collect()
}

fn task(id: String, subtask: Subtask, units: u32, zone: String, corners: Vec<u8>) -> Task {
    Task {
        id,
        subtask,
        units,
        zone,
        corners,
        predecessors: Vec::new(),
    }
}

/// Pushes one task per segment; a single segment keeps the plain id.
fn push_segmented(
    out: &mut Vec<Task>,
    base: &str,
    kind: Subtask,
    units: u32,
    parts: u32,
    zone: &str,
    corners: &[u8],
) {
    let pieces = split(units, parts);
    let many = pieces.len() > 1;
    for (s, u) in pieces.into_iter().enumerate() {
        let id = if many {
            format!("{base}.{}", s + 1)
        } else {
            base.to_string()
        };
        out.push(task(id, kind, u, zone.to_string(), corners.to_vec()));
    }
}

fn locate_tasks(cfg: &MeshConfig) -> Vec<Task> {
    use Subtask::*;
    let (n, m) = (cfg.main_bars, cfg.distribution_bars);
    let mut out = Vec::new();
    let chairs = cfg.chairs_per_support.unwrap_or(n);
    for k in 1..=cfg.supports {
        out.push(task(
            format!("S1{k}"),
            PlaceSupports,
            chairs,
            format!("support-{k}"),
            vec![],
        ));
    }
    let mesh = |out: &mut Vec<Task>, base: &str, kind, units, parts, zone: &str| {
        push_segmented(out, base, kind, units, parts, zone, &[]);
    };
    mesh(
        &mut out,
        "S21",
        TransportRebar,
        n + m,
        cfg.transport_batches,
        "stock",
    );
    mesh(
        &mut out,
        "S31",
        MarkRebar,
        cfg.marks_per_bar * (n + m),
        cfg.marking_batches,
        "mesh",
    );
    mesh(
        &mut out,
        "S41",
        PlaceMainBars,
        n,
        cfg.main_bar_batches,
        "mesh",
    );
    mesh(
        &mut out,
        "S51",
        PlaceDistributionBars,
        m,
        cfg.distribution_bar_batches,
        "mesh",
    );
    for c in 1..=4u8 {
        out.push(task(
            format!("S6{c}"),
            TieCorner,
            1,
            format!("corner-{c}"),
            vec![c],
        ));
    }
    // Edges clockwise from the top: top and bottom run along M, right and left along N.
    let edge_len = [m - 2, n - 2, m - 2, n - 2];
    for (e, len) in (1..=4u8).zip(edge_len) {
        let corners = [e, e % 4 + 1];
        push_segmented(
            &mut out,
            &format!("S7{e}"),
            TieEdge,
            len,
            cfg.edge_segments,
            &format!("edge-{e}"),
            &corners,
        );
    }
    for col in 1..=m.saturating_sub(2) {
        push_segmented(
            &mut out,
            &format!("S8{col}"),
            TieMiddle,
            n - 2,
            cfg.middle_segments,
            &format!("middle-{col}"),
            &[],
        );
    }
    out
}

fn linked(rule: &Rule, a: &Task, b: &Task) -> bool {
    a.subtask == rule.0
        && b.subtask == rule.1
        && match rule.2 {
            RuleScope::All => true,
            RuleScope::Adjacent => a.corners.iter().any(|c| b.corners.contains(c)),
        }
}

fn link(tasks: &mut [Task], rules: &[Rule]) -> Result<DiGraph<usize, ()>, TaskModelError> {
    let mut g = DiGraph::new();
    let nodes: Vec<NodeIndex> = (0..tasks.len()).map(|i| g.add_node(i)).collect();
    // Visit only pairs of the rule's two types, so the cost is the sum of those products rather
    // than all task pairs times all rules.
    let of = |k: Subtask| -> Vec<usize> {
        (0..tasks.len())
            .filter(|&i| tasks[i].subtask == k)
            .collect()
    };
    for rule in rules {
        for &i in &of(rule.0) {
            for &j in &of(rule.1) {
                if linked(rule, &tasks[i], &tasks[j]) && g.find_edge(nodes[i], nodes[j]).is_none() {
                    g.add_edge(nodes[i], nodes[j], ());
                }
            }
        }
    }
    if let Err(cycle) = toposort(&g, None) {
        let task = tasks[g[cycle.node_id()]].id.clone();
        return Err(TaskModelError::Cycle { task });
    }
    for e in g.raw_edges() {
        let id = tasks[g[e.source()]].id.clone();
        tasks[g[e.target()]].predecessors.push(id);
    }
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use Subtask::*;

    fn by_id<'a>(m: &'a TaskModel, id: &str) -> &'a Task {
        m.tasks.iter().find(|t| t.id == id).unwrap()
    }

    #[test]
    fn five_by_five_matches_table_1() {
        let m = TaskModel::generate(&MeshConfig::default()).unwrap();
        let ids: Vec<&str> = m.tasks.iter().map(|t| t.id.as_str()).collect();
        let want = [
            "S11", "S12", "S21", "S31", "S41", "S51", "S61", "S62", "S63", "S64", "S71", "S72",
            "S73", "S74", "S81", "S82", "S83",
        ];
        assert_eq!(ids, want);
        let units: Vec<u32> = m.tasks.iter().map(|t| t.units).collect();
        assert_eq!(units, [5, 5, 10, 20, 5, 5, 1, 1, 1, 1, 3, 3, 3, 3, 3, 3, 3]);
        assert_eq!(m.ties(), 25);
        let kinds: Vec<u8> = m.tasks.iter().map(|t| t.subtask.number()).collect();
        assert_eq!(kinds, [1, 1, 2, 3, 4, 5, 6, 6, 6, 6, 7, 7, 7, 7, 8, 8, 8]);
    }

    #[test]
    fn five_by_five_precedence() {
        let m = TaskModel::generate(&MeshConfig::default()).unwrap();
        let preds = |id| {
            let mut p = by_id(&m, id).predecessors.clone();
            p.sort();
            p
        };
        assert!(preds("S11").is_empty() && preds("S21").is_empty());
        assert_eq!(preds("S31"), ["S21"]);
        assert_eq!(preds("S41"), ["S11", "S12", "S31"]);
        assert_eq!(preds("S51"), ["S41"]);
        assert_eq!(preds("S63"), ["S51"]);
        assert_eq!(preds("S71"), ["S61", "S62"]);
        assert_eq!(preds("S74"), ["S61", "S64"]);
        assert_eq!(preds("S82"), ["S61", "S62", "S63", "S64"]);
    }

    #[test]
    fn fifteen_scales_the_same_rules() {
        let m = TaskModel::generate(&MeshConfig::square(15)).unwrap();
        assert_eq!(m.ties(), 225);
        assert_eq!(
            m.tasks.iter().filter(|t| t.subtask == TieMiddle).count(),
            13
        );
        assert!(m
            .tasks
            .iter()
            .filter(|t| t.subtask == TieEdge)
            .all(|t| t.units == 13));
        assert_eq!(by_id(&m, "S813").predecessors.len(), 4);
        assert_eq!(m.tasks.len(), 2 + 4 + 4 + 4 + 13);
    }

    #[test]
    fn finer_granularity_splits_units() {
        let cfg = MeshConfig {
            edge_segments: 2,
            middle_segments: 3,
            ..MeshConfig::square(15)
        };
        let m = TaskModel::generate(&cfg).unwrap();
        assert_eq!(m.ties(), 225);
        assert_eq!(by_id(&m, "S71.1").units + by_id(&m, "S71.2").units, 13);
        assert_eq!(by_id(&m, "S71.2").predecessors.len(), 2);
        assert!(m.tasks.iter().any(|t| t.id == "S813.3"));
    }

    #[test]
    fn unknown_subtask_and_cycle_are_errors() {
        let mut cfg = MeshConfig::default();
        cfg.precedence.push(PrecedenceRule {
            first: "tie_all".into(),
            then: "T8".into(),
            scope: RuleScope::All,
        });
        let e = TaskModel::generate(&cfg).unwrap_err();
        assert!(
            matches!(
                e,
                TaskModelError::UnknownSubtask {
                    rule: 7,
                    field: "first",
                    ..
                }
            ),
            "{e}"
        );
        let mut cfg = MeshConfig::default();
        cfg.precedence.push(PrecedenceRule {
            first: "T8".into(),
            then: "T1".into(),
            scope: RuleScope::All,
        });
        let e = TaskModel::generate(&cfg).unwrap_err();
        assert!(matches!(e, TaskModelError::Cycle { .. }), "{e}");
        assert!(e.to_string().contains("cycle"));
    }

    #[test]
    fn batches_split_transport_marking_and_placing_and_keep_the_order() {
        let m = TaskModel::generate(&MeshConfig::square(15).batched(3)).unwrap();
        let of = |k: Subtask| -> Vec<&Task> { m.tasks.iter().filter(|t| t.subtask == k).collect() };
        let units = |k| of(k).iter().map(|t| t.units).collect::<Vec<u32>>();
        assert_eq!(units(TransportRebar), [10, 10, 10]);
        assert_eq!(units(MarkRebar), [20, 20, 20]);
        assert_eq!(units(PlaceMainBars), [5, 5, 5]);
        assert_eq!(units(PlaceDistributionBars), [5, 5, 5]);
        assert_eq!(of(TransportRebar)[1].id, "S21.2");
        // Every marking batch waits for every transport batch (rule scope `all`).
        for mark in of(MarkRebar) {
            assert_eq!(mark.predecessors, ["S21.1", "S21.2", "S21.3"]);
        }
        assert_eq!(m.ties(), 225);
        // One batch is Table 1's single task, and the default serializes as before.
        let plain = MeshConfig::square(15);
        assert_eq!(
            TaskModel::generate(&plain.clone().batched(1))
                .unwrap()
                .tasks,
            TaskModel::generate(&plain).unwrap().tasks
        );
        let json = serde_json::to_string(&plain).unwrap();
        assert!(!json.contains("batches"), "{json}");
        let bad = MeshConfig {
            marking_batches: 0,
            ..plain
        };
        assert!(TaskModel::generate(&bad).is_err());
    }

    #[test]
    fn config_rejects_unknown_fields_and_small_meshes() {
        assert!(serde_json::from_str::<MeshConfig>(r#"{"main_bar": 5}"#).is_err());
        let cfg: MeshConfig = serde_json::from_str(r#"{"main_bars": 1}"#).unwrap();
        assert!(matches!(
            TaskModel::generate(&cfg),
            Err(TaskModelError::BadParameter {
                field: "main_bars",
                ..
            })
        ));
        let huge = MeshConfig {
            middle_segments: u32::MAX,
            ..MeshConfig::square(1000)
        };
        assert!(TaskModel::generate(&huge).is_err());
        let two = TaskModel::generate(&MeshConfig::square(2)).unwrap();
        assert_eq!((two.tasks.len(), two.ties()), (10, 4));
    }
}
