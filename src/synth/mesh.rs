//! Task decomposition of one N×M rebar mesh into the segments a session records, in assembly order.
//!
//! Follows Table 1 and Figures 2–3 of the DRL-UAS paper: two supports (S11, S12), transport (S21),
//! marking (S31), main bars (S41), distribution bars (S51), four corners (S61–S64), four edges
//! (S71–S74) and one middle column per interior main bar (S81, S82, … for a 5×5 mesh: three).
//! Transport and marking are split where an annotator would see separate actions: one segment per
//! trip, and one marking pass per bar direction. The timing of the items is left to `generate`.

use rand::Rng;

use super::SynthConfig;
use crate::domain::Subtask;

/// One segment-to-be: a subtask on a group of units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorkItem {
    /// The subtask performed.
    pub subtask: Subtask,
    /// Units in the group: chairs, bars, marks or intersections.
    pub units: u32,
}

fn item(subtask: Subtask, units: u32) -> WorkItem {
    WorkItem { subtask, units }
}

/// Chairs under one support line spanning the main bars: one every `chair_spacing_m` at most, plus
/// the end chair (calibration §5: chairs < 0.9 m apart).
pub fn chairs_per_support(main_bars: u32, cfg: &SynthConfig) -> u32 {
    let span_m = f64::from(main_bars.saturating_sub(1)) * cfg.bar_spacing_m;
    let gaps = (span_m / cfg.chair_spacing_m).ceil().max(1.0);
    // Bounded by the validated mesh size (≤ 1000 bars) over a positive spacing, so it fits in u32
    // unless spacings are absurd; saturate rather than wrap.
    (gaps as u32).saturating_add(1)
}

/// Splits `bars` into transport trips of `cfg.bars_per_trip` bars (the last trip takes the rest).
fn transport_trips(bars: u32, cfg: &SynthConfig, rng: &mut impl Rng) -> Vec<WorkItem> {
    let [lo, hi] = cfg.bars_per_trip;
    let mut left = bars;
    let mut trips = Vec::new();
    while left > 0 {
        let carry = rng.random_range(lo..=hi).min(left);
        trips.push(item(Subtask::TransportRebar, carry));
        left -= carry;
    }
    trips
}

/// The work items of one `[main, distribution]` mesh, in the order a worker does them: supports,
/// transport, marking, main bars, distribution bars, then tying corners, edges and middles.
///
/// Sides below 3 (which [`SynthConfig::validate`] rejects) are treated as 3, so every subtask keeps
/// at least one unit.
pub fn decompose(mesh: [u32; 2], cfg: &SynthConfig, rng: &mut impl Rng) -> Vec<WorkItem> {
    let [main, dist] = mesh.map(|side| side.max(3));
    let chairs = chairs_per_support(main, cfg);
    let mut items = vec![
        item(Subtask::PlaceSupports, chairs),
        item(Subtask::PlaceSupports, chairs),
    ];
    items.extend(transport_trips(main + dist, cfg, rng));
    // Calibration §7.1 "Mark spacing": about two marks per bar line, one at each end.
    items.push(item(Subtask::MarkRebar, 2 * main));
    items.push(item(Subtask::MarkRebar, 2 * dist));
    items.push(item(Subtask::PlaceMainBars, main));
    items.push(item(Subtask::PlaceDistributionBars, dist));
    items.extend((0..4).map(|_| item(Subtask::TieCorner, 1)));
    // Edges alternate between an outer main bar (dist − 2 ties) and an outer distribution bar
    // (main − 2 ties), walking round the mesh from corner to corner.
    for _ in 0..2 {
        items.push(item(Subtask::TieEdge, dist - 2));
        items.push(item(Subtask::TieEdge, main - 2));
    }
    items.extend((0..main - 2).map(|_| item(Subtask::TieMiddle, dist - 2)));
    items
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn units_of(items: &[WorkItem], s: Subtask) -> u32 {
        items
            .iter()
            .filter(|i| i.subtask == s)
            .map(|i| i.units)
            .sum()
    }

    #[test]
    fn every_intersection_and_bar_is_covered_once() {
        let cfg = SynthConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for mesh in [[5, 5], [15, 15], [7, 11], [3, 3]] {
            let items = decompose(mesh, &cfg, &mut rng);
            let [m, d] = mesh;
            let ties = units_of(&items, Subtask::TieCorner)
                + units_of(&items, Subtask::TieEdge)
                + units_of(&items, Subtask::TieMiddle);
            assert_eq!(ties, m * d);
            assert_eq!(units_of(&items, Subtask::TransportRebar), m + d);
            assert_eq!(units_of(&items, Subtask::PlaceMainBars), m);
            assert_eq!(units_of(&items, Subtask::PlaceDistributionBars), d);
            assert!(items.iter().all(|i| i.units >= 1));
        }
    }

    #[test]
    fn five_by_five_matches_figure_two() {
        let cfg = SynthConfig::default();
        let items = decompose([5, 5], &cfg, &mut ChaCha8Rng::seed_from_u64(3));
        let count = |s| items.iter().filter(|i| i.subtask == s).count();
        assert_eq!(count(Subtask::PlaceSupports), 2);
        assert_eq!(count(Subtask::TieCorner), 4);
        assert_eq!(count(Subtask::TieEdge), 4);
        assert_eq!(count(Subtask::TieMiddle), 3);
        assert_eq!(chairs_per_support(5, &cfg), 2);
        assert_eq!(chairs_per_support(15, &cfg), 5);
    }

    #[test]
    fn order_follows_the_assembly() {
        let cfg = SynthConfig::default();
        let items = decompose([9, 9], &cfg, &mut ChaCha8Rng::seed_from_u64(5));
        let order: Vec<usize> = items
            .iter()
            .map(|i| Subtask::ALL.iter().position(|s| *s == i.subtask).unwrap())
            .collect();
        assert!(order.windows(2).all(|w| w[0] <= w[1]));
    }
}
