//! The subtask and skill vocabulary of the synthetic campaign, and the labels an annotator would type.
//!
//! The ids match `DESIGN.md` (Domain model): canonical subtask ids with T-codes from Table 1 of the
//! paper, and the skill levels `apprentice`, `journeyman`, `expert`.

use crate::domain::Subtask;

/// The labels written into synthetic annotations, each with the canonical subtask id it stands for,
/// so the ingest label map can map them back.
pub fn default_labels() -> Vec<(&'static str, &'static str)> {
    Subtask::ALL.iter().map(|s| (s.label(), s.id())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Skill;

    #[test]
    fn labels_map_back_to_every_subtask_once() {
        let labels = default_labels();
        assert_eq!(labels.len(), 8);
        for s in Subtask::ALL {
            assert_eq!(labels.iter().filter(|(_, id)| *id == s.id()).count(), 1);
        }
    }

    #[test]
    fn serde_ids_match_canonical_ids() {
        for s in Subtask::ALL {
            assert_eq!(
                serde_json::to_string(&s).unwrap(),
                format!("\"{}\"", s.id())
            );
        }
        for k in Skill::ALL {
            assert_eq!(
                serde_json::to_string(&k).unwrap(),
                format!("\"{}\"", k.id())
            );
        }
    }
}
