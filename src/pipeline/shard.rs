//! Shards of a stage's independent work (`--shard I/N`): the items whose place in the stage's
//! own order is `I` modulo `N`, so that N jobs of a batch engine (a Slurm array, a Kubernetes
//! Indexed Job) each do one part and a merge puts the parts back in order.

use serde::{Deserialize, Serialize};

/// Shard `index` of `count` (0-based), with `0 <= index < count <= MAX_SHARDS`; read from a
/// file, it is checked as `--shard` is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "Unchecked")]
pub struct Shard {
    /// This shard, 0-based.
    pub index: u32,
    /// Shards in all.
    pub count: u32,
}

impl Shard {
    /// Whether item `k` of the stage's order is this shard's.
    pub fn takes(&self, k: usize) -> bool {
        k as u64 % u64::from(self.count) == u64::from(self.index)
    }
}

/// The most shards a stage may be cut into.
pub const MAX_SHARDS: u32 = 10_000;

/// A shard as a file states it, before [`Shard::new`] checks it.
#[derive(Deserialize)]
struct Unchecked {
    index: u32,
    count: u32,
}

impl TryFrom<Unchecked> for Shard {
    type Error = String;
    fn try_from(u: Unchecked) -> Result<Shard, String> {
        Shard::new(u.index, u.count).ok_or_else(|| {
            format!(
                "shard {}/{}: expected 0 <= index < count <= {MAX_SHARDS}",
                u.index, u.count
            )
        })
    }
}

impl Shard {
    /// Shard `index` of `count`, when `0 <= index < count <= MAX_SHARDS`.
    pub fn new(index: u32, count: u32) -> Option<Shard> {
        (index < count && count <= MAX_SHARDS).then_some(Shard { index, count })
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    /// `I/N`, with `0 <= I < N <= MAX_SHARDS`.
    fn from_str(text: &str) -> Result<Shard, String> {
        let bad =
            || format!("expected I/N with 0 <= I < N <= {MAX_SHARDS} (e.g. 0/4), found `{text}`");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u32 = i.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        Shard::new(index, count).ok_or_else(bad)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_split_every_item_exactly_once() {
        let shards: Vec<Shard> = (0..4).map(|i| format!("{i}/4").parse().unwrap()).collect();
        for k in 0..23 {
            assert_eq!(shards.iter().filter(|s| s.takes(k)).count(), 1, "item {k}");
        }
        assert_eq!(shards[3].to_string(), "3/4");
        for bad in ["4/4", "1/0", "a/3", "3", "-1/2", "0/10001"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert!("9999/10000".parse::<Shard>().is_ok());
    }

    #[test]
    fn a_shard_read_from_a_file_is_checked_as_the_flag_is() {
        let ok: Shard = serde_json::from_str(r#"{"index": 1, "count": 4}"#).unwrap();
        assert_eq!(ok, Shard::new(1, 4).unwrap());
        for bad in [
            r#"{"index": 0, "count": 4294967295}"#,
            r#"{"index": 4, "count": 4}"#,
            r#"{"index": 0, "count": 0}"#,
        ] {
            let e = serde_json::from_str::<Shard>(bad).unwrap_err().to_string();
            assert!(
                e.contains("expected 0 <= index < count <= 10000"),
                "{bad}: {e}"
            );
        }
    }
}
