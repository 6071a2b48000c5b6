//! `Plan`: a complete schedule in index space (executor, start, end per task), the common output
//! of the simulator, the dispatching rules, the GA and the exact search.

/// Marker for "no task" / "no executor" in index arrays.
pub const NONE: u32 = u32::MAX;

/// A complete schedule over a `Problem`'s indices.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Executor of each task.
    pub exec: Vec<u32>,
    /// Start of each task.
    pub start: Vec<f64>,
    /// End of each task.
    pub end: Vec<f64>,
}

impl Plan {
    /// The latest end.
    pub fn makespan(&self) -> f64 {
        self.end.iter().copied().fold(0.0, f64::max)
    }

    /// Tasks of executor `k` in start order (ties by end, then index).
    pub fn sequence(&self, k: usize) -> Vec<u32> {
        let mut seq: Vec<u32> = (0..self.exec.len() as u32)
            .filter(|&i| self.exec[i as usize] == k as u32)
            .collect();
        seq.sort_by(|&a, &b| {
            self.key(a)
                .partial_cmp(&self.key(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        seq
    }

    fn key(&self, i: u32) -> (f64, f64, u32) {
        (self.start[i as usize], self.end[i as usize], i)
    }
}
