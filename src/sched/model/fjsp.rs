//! FJSPLIB (Brandimarte `.fjs`) import: jobs become precedence chains of tasks `J<j>.O<k>` on
//! executors `M<m>` (both 1-based), one duration per eligible machine.
//!
//! The file is read as one whitespace-separated token stream (as the format allows), but each
//! token keeps its line so errors can say where they are. The header's machine count is taken as
//! given: machines that no operation uses are allowed (mk06, mk08, mk10 have some).

use super::instance::{DurationSpec, ExecutorSpec, Instance, TaskSpec};
use crate::domain::ExecutorKind;

/// Error in an `.fjs` file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FjspError {
    /// The file ended early.
    #[error("fjs: unexpected end of file after line {line}: expected {expected}")]
    Eof {
        /// Last line read.
        line: usize,
        /// What was still needed.
        expected: String,
    },
    /// A token is not a number of the right kind.
    #[error("fjs line {line}: expected {expected}, found '{token}'")]
    BadToken {
        /// 1-based line.
        line: usize,
        /// The token.
        token: String,
        /// What was expected.
        expected: String,
    },
    /// A machine id outside 1..=M.
    #[error(
        "fjs line {line}: machine id {machine} out of range, expected 1..={machines} (header)"
    )]
    MachineOutOfRange {
        /// 1-based line.
        line: usize,
        /// The id found.
        machine: u64,
        /// M from the header.
        machines: u64,
    },
    /// A machine listed twice for one operation.
    #[error("fjs line {line}: machine {machine} listed twice for job {job} operation {op}")]
    RepeatedMachine {
        /// 1-based line.
        line: usize,
        /// Machine id.
        machine: u64,
        /// Job (1-based).
        job: usize,
        /// Operation (1-based).
        op: usize,
    },
    /// Tokens after the last job.
    #[error("fjs line {line}: unexpected token '{token}' after the last job ({jobs} jobs in the header)")]
    Trailing {
        /// 1-based line.
        line: usize,
        /// The token.
        token: String,
        /// J from the header.
        jobs: usize,
    },
}

struct Tokens<'a> {
    items: Vec<(usize, &'a str)>,
    pos: usize,
}

// Counts above this are not plausible for an FJSP file and would only make us allocate wildly.
const MAX_COUNT: u64 = 1_000_000;
/// The most machines an `.fjs` header may declare: the executors are made from the header
/// alone, before any operation is read (Brandimarte's largest has 15).
pub const MAX_MACHINES: u64 = 10_000;

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        let items = text
            .lines()
            .enumerate()
            .flat_map(|(l, s)| s.split_whitespace().map(move |t| (l + 1, t)))
            .collect();
        Tokens { items, pos: 0 }
    }

    fn next(&mut self, expected: &str) -> Result<(usize, &'a str), FjspError> {
        let line = self
            .items
            .get(self.pos.saturating_sub(1))
            .map_or(0, |t| t.0);
        let t = *self.items.get(self.pos).ok_or_else(|| FjspError::Eof {
            line,
            expected: expected.into(),
        })?;
        self.pos += 1;
        Ok(t)
    }

    /// A non-negative integer within [min, MAX_COUNT].
    fn int(&mut self, expected: &str, min: u64) -> Result<(usize, u64), FjspError> {
        self.int_to(expected, min, MAX_COUNT)
    }

    /// A non-negative integer within [min, max]; the error names both ends.
    fn int_to(&mut self, expected: &str, min: u64, max: u64) -> Result<(usize, u64), FjspError> {
        let (line, tok) = self.next(expected)?;
        match tok.parse::<u64>() {
            Ok(v) if (min..=max).contains(&v) => Ok((line, v)),
            _ => Err(FjspError::BadToken {
                line,
                token: tok.into(),
                expected: format!("{expected} (integer ≥ {min}, at most {max})"),
            }),
        }
    }
}

/// Parses an `.fjs` file into an instance named `name`.
pub fn parse_fjs(name: &str, text: &str) -> Result<Instance, FjspError> {
    let mut tok = Tokens::new(text);
    let (_, jobs) = tok.int("number of jobs", 1)?;
    let (header_line, machines) = tok.int_to("number of machines", 1, MAX_MACHINES)?;
    skip_average(&mut tok, header_line);
    let mut inst = Instance {
        name: name.into(),
        time_unit: "unit".into(),
        tasks: Vec::new(),
        executors: (1..=machines)
            .map(|m| ExecutorSpec {
                id: format!("M{m}"),
                kind: ExecutorKind::Machine,
                skill: None,
            })
            .collect(),
        durations: Vec::new(),
    };
    for j in 1..=jobs as usize {
        let (_, ops) = tok.int(&format!("operation count of job {j}"), 1)?;
        for o in 1..=ops as usize {
            parse_operation(&mut tok, &mut inst, machines, j, o)?;
        }
    }
    if let Some(&(line, t)) = tok.items.get(tok.pos) {
        return Err(FjspError::Trailing {
            line,
            token: t.into(),
            jobs: jobs as usize,
        });
    }
    Ok(inst)
}

/// The optional third header number (average flexibility) sits on the header line only.
fn skip_average(tok: &mut Tokens<'_>, header_line: usize) {
    if let Some(&(line, t)) = tok.items.get(tok.pos) {
        if line == header_line && t.parse::<f64>().is_ok() {
            tok.pos += 1;
        }
    }
}

fn parse_operation(
    tok: &mut Tokens<'_>,
    inst: &mut Instance,
    machines: u64,
    j: usize,
    o: usize,
) -> Result<(), FjspError> {
    let id = format!("J{j}.O{o}");
    let (_, k) = tok.int(&format!("machine count of job {j} operation {o}"), 1)?;
    let mut seen = Vec::new();
    for _ in 0..k {
        let (line, m) = tok.int(&format!("machine id for job {j} operation {o}"), 0)?;
        if m == 0 || m > machines {
            return Err(FjspError::MachineOutOfRange {
                line,
                machine: m,
                machines,
            });
        }
        if seen.contains(&m) {
            return Err(FjspError::RepeatedMachine {
                line,
                machine: m,
                job: j,
                op: o,
            });
        }
        seen.push(m);
        let (_, p) = tok.int(
            &format!("processing time of job {j} operation {o} on machine {m}"),
            0,
        )?;
        inst.durations.push(DurationSpec {
            task: id.clone(),
            executor: format!("M{m}"),
            point: p as f64,
            svtnn: None,
        });
    }
    let predecessors = if o > 1 {
        vec![format!("J{j}.O{}", o - 1)]
    } else {
        vec![]
    };
    inst.tasks.push(TaskSpec {
        id,
        subtask: None,
        units: 1,
        predecessors,
        zone: None,
    });
    Ok(())
}

/// Writes a job shop as an `.fjs` file (`parse_fjs` reads it back): tasks must be `J<j>.O<o>`
/// chains numbered from 1 on machines `M<m>`, with integral times, as `parse_fjs` and the
/// random job-shop generator make them. Anything else is an error naming the task.
pub fn to_fjs(inst: &Instance) -> Result<String, String> {
    let machine = |id: &str| -> Result<usize, String> {
        id.strip_prefix('M')
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|&n| (1..=inst.executors.len()).contains(&n))
            .ok_or_else(|| format!("executor '{id}' is not M1..M{}", inst.executors.len()))
    };
    let mut jobs: Vec<Vec<Vec<(usize, f64)>>> = Vec::new();
    for t in &inst.tasks {
        let (j, o) =
            t.id.strip_prefix('J')
                .and_then(|r| r.split_once(".O"))
                .and_then(|(j, o)| Some((j.parse::<usize>().ok()?, o.parse::<usize>().ok()?)))
                .ok_or_else(|| format!("task '{}' is not named J<job>.O<operation>", t.id))?;
        if j != jobs.len() && j != jobs.len() + 1 || j == 0 {
            return Err(format!(
                "task '{}': jobs must be numbered 1, 2, … in order",
                t.id
            ));
        }
        if j == jobs.len() + 1 {
            jobs.push(Vec::new());
        }
        let ops = &mut jobs[j - 1];
        let chained = match o {
            1 => t.predecessors.is_empty(),
            _ => t.predecessors == [format!("J{j}.O{}", o - 1)],
        };
        if o != ops.len() + 1 || !chained {
            return Err(format!(
                "task '{}': operations of a job must be numbered 1, 2, … each after the last",
                t.id
            ));
        }
        ops.push(Vec::new());
    }
    for d in &inst.durations {
        let task = inst.tasks.iter().position(|t| t.id == d.task);
        let Some(i) = task else {
            return Err(format!("duration of unknown task '{}'", d.task));
        };
        if d.point.fract() != 0.0 || d.point < 0.0 {
            return Err(format!(
                "task '{}' on {}: .fjs times are integers ≥ 0, found {}",
                d.task, d.executor, d.point
            ));
        }
        let (mut job, mut op) = (0, i);
        while op >= jobs[job].len() {
            op -= jobs[job].len();
            job += 1;
        }
        jobs[job][op].push((machine(&d.executor)?, d.point));
    }
    let mut out = format!("{} {}\n", jobs.len(), inst.executors.len());
    for ops in &jobs {
        let mut line = ops.len().to_string();
        for options in ops {
            line.push_str(&format!(" {}", options.len()));
            for (m, p) in options {
                line.push_str(&format!(" {m} {p}"));
            }
        }
        out.push_str(&line);
        out.push('\n');
    }
    Ok(out)
}

/// Best-known makespans of Brandimarte mk01–mk10 (`shared/fixtures/fjsp/BOUNDS.md`).
pub const BRANDIMARTE_BKS: [(&str, f64); 10] = [
    ("mk01", 40.0),
    ("mk02", 26.0),
    ("mk03", 204.0),
    ("mk04", 60.0),
    ("mk05", 172.0),
    ("mk06", 57.0),
    ("mk07", 139.0),
    ("mk08", 523.0),
    ("mk09", 307.0),
    ("mk10", 195.0),
];

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse_fjs("t", text).unwrap_err().to_string()
    }

    #[test]
    fn parses_a_small_file() {
        let inst = parse_fjs("t", "2 3 1.5\n2 1 1 4 2 2 5 3 6\n1 1 3 2\n\n").unwrap();
        let ids: Vec<&str> = inst.tasks.iter().map(|t| t.id.as_str()).collect();
        assert_eq!(ids, ["J1.O1", "J1.O2", "J2.O1"]);
        assert_eq!(inst.tasks[1].predecessors, ["J1.O1"]);
        assert_eq!(inst.executors.len(), 3);
        assert_eq!(inst.durations.len(), 4);
        assert_eq!(inst.durations[2].executor, "M3");
    }

    #[test]
    fn errors_name_line_and_token() {
        assert!(err("2 3\n1 1 4 2\n").contains("line 2: machine id 4 out of range"));
        assert!(err("1 3\n1 1 2 x\n").contains("line 2: expected processing time of job 1 operation 1 on machine 2 (integer ≥ 0, at most 1000000), found 'x'"));
        assert!(err("1 3\n1 1 2 2.5\n").contains("found '2.5'"));
        assert!(err("2 3\n1 1 2 2\n")
            .contains("end of file after line 2: expected operation count of job 2"));
        assert!(err("1 3\n1 1 2 2 7\n").contains("unexpected token '7'"));
        assert!(err("1 3\n1 2 2 2 2 3\n").contains("machine 2 listed twice"));
        assert!(err("1 10001\n1 1 1 1\n").contains(
            "line 1: expected number of machines (integer ≥ 1, at most 10000), found '10001'"
        ));
        assert!(err("1 3\n1 0\n").contains(
            "machine count of job 1 operation 1 (integer ≥ 1, at most 1000000), found '0'"
        ));
    }

    #[test]
    fn written_files_read_back_as_the_same_shop() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let inst = crate::rl::train::instances::random_fjsp(&mut rng, "r", 6, 4);
        let text = to_fjs(&inst).unwrap();
        let back = parse_fjs("r", &text).unwrap();
        assert_eq!(to_fjs(&back).unwrap(), text);
        let ids = |i: &Instance| i.tasks.iter().map(|t| t.id.clone()).collect::<Vec<_>>();
        assert_eq!(ids(&back), ids(&inst));
        let times = |i: &Instance| {
            let mut d: Vec<(String, String, u64)> = i
                .durations
                .iter()
                .map(|d| (d.task.clone(), d.executor.clone(), d.point as u64))
                .collect();
            d.sort();
            d
        };
        assert_eq!(times(&back), times(&inst));
        let mk = parse_fjs("mk", "2 3 1.5\n2 1 1 4 2 2 5 3 6\n1 1 3 2\n").unwrap();
        assert_eq!(to_fjs(&mk).unwrap(), "2 3\n2 1 1 4 2 2 5 3 6\n1 1 3 2\n");
        let mut odd = mk.clone();
        odd.tasks[0].id = "first".into();
        assert!(to_fjs(&odd).unwrap_err().contains("'first'"));
        let mut frac = mk;
        frac.durations[0].point = 2.5;
        assert!(to_fjs(&frac).unwrap_err().contains("found 2.5"));
    }

    #[test]
    fn brandimarte_files_parse() {
        let ops = [55, 58, 150, 90, 106, 150, 100, 225, 240, 240];
        for (k, want) in ops.iter().enumerate() {
            let Some(text) = crate::sched::testutil::brandimarte(k + 1) else {
                continue;
            };
            let inst = parse_fjs("mk", &text).unwrap();
            assert_eq!(inst.tasks.len(), *want, "mk{:02}", k + 1);
        }
    }
}
