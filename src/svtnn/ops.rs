//! Arithmetic on [`Svtnn`]: Deli & Şubaş addition, subtraction and positive scaling, the
//! vertex-wise max used for joins, and the exact α-cut max on a grid ([`AlphaCuts`]).
//!
//! Degrees follow the Deli rule throughout: T of a result is the min of the operands' T, I and
//! F the max (a sum or join is no more trustworthy than its weakest part; reference §2.4).
//! Ye 2017's algebraic rules, which make a sum *more* certain than its parts, are deliberately
//! absent: they suit aggregating opinions about one task, not adding durations.
//!
//! Exact propagation works on the unit-height shape τ and carries T, I, F as scalars beside it,
//! as the reference recommends (§2.5, "extra caveat for Deli semantics"): with unequal heights
//! the exact max of truth cuts is not a trapezoid in the vertices.

use super::number::{Svtnn, SvtnnError};
use serde::{Deserialize, Serialize};

impl Svtnn {
    /// Deli & Şubaş addition: ⟨(a1+b1, a2+b2, a3+b3, a4+b4); T∧T', I∨I', F∨F'⟩.
    ///
    /// Source: Deli & Şubaş (2017) \[R\]; the vertex part matches the Nokia `fuzzy-set` docs
    /// vector (1,3,8,10)+(2,5,7,8) = (3,8,15,18) \[V-code\]. Exact (extension principle) for
    /// non-interactive durations.
    pub fn add(&self, other: &Svtnn) -> Svtnn {
        let a = std::array::from_fn(|k| self.a[k] + other.a[k]);
        self.with_joined_degrees(a, other)
    }

    /// Deli & Şubaş subtraction: ⟨(a1−b4, a2−b3, a3−b2, a4−b1); T∧T', I∨I', F∨F'⟩.
    ///
    /// Source: Deli & Şubaş (2017) \[R\]; vertex part matches the Nokia `fuzzy-set` docs vector
    /// (1,3,8,10)−(2,5,7,8) = (−7,−4,3,8) \[V-code\]. The result may be negative (it is a
    /// difference, not a duration).
    pub fn sub(&self, other: &Svtnn) -> Svtnn {
        let b = other.a;
        let a = [
            self.a[0] - b[3],
            self.a[1] - b[2],
            self.a[2] - b[1],
            self.a[3] - b[0],
        ];
        self.with_joined_degrees(a, other)
    }

    /// Scaling by a positive unit count k: ⟨(k·a1, k·a2, k·a3, k·a4); T, I, F⟩.
    ///
    /// Source: Deli & Şubaş (2017), γ·ã for γ > 0 \[R\]; reproduces the reference's 2A vector \[D\].
    /// Degrees are unchanged: k units of one task are modelled as one draw stretched k times
    /// (fully dependent units), which is the pessimistic reading of "k units take k·d".
    /// Errors with [`SvtnnError::BadScale`] unless k is finite and > 0.
    pub fn scale(&self, k: f64) -> Result<Svtnn, SvtnnError> {
        if !(k.is_finite() && k > 0.0) {
            return Err(SvtnnError::BadScale { value: k });
        }
        Ok(Svtnn {
            a: self.a.map(|v| v * k),
            ..*self
        })
    }

    /// Vertex-wise max for joins (completion after several predecessors):
    /// ⟨(a1∨b1, a2∨b2, a3∨b3, a4∨b4); T∧T', I∨I', F∨F'⟩.
    ///
    /// Source: the common engineering approximation (Sakawa & Kubota, EJOR 2000 \[R\]; preprints.org
    /// 202510.2505 \[V-text\]). Properties \[D\], checked on 20,000 random pairs in the reference:
    /// on the unit-height shape it is *exact* at α = 0 (support) and α = 1 (core), and between
    /// them its cut endpoints are never below the exact max's, so it is *pessimistic* (late).
    /// Use [`Svtnn::max_alpha_grid`] where the error matters.
    pub fn max_vertex(&self, other: &Svtnn) -> Svtnn {
        let a = std::array::from_fn(|k| self.a[k].max(other.a[k]));
        self.with_joined_degrees(a, other)
    }

    /// The exact max of `items` on a grid of `grid + 1` levels 0, 1/grid, …, 1 of the unit-height
    /// shape: at each level, the max of the lower ends and the max of the upper ends.
    ///
    /// Source: extension principle for non-interactive variables on α-cuts; exact for earliest
    /// finish times because max and + are monotone (Dubois, Fargier & Fortemps, EJOR 147 (2003);
    /// Fortin & Dubois, gradual numbers) \[D/R\]. The result is piecewise linear, generally not a
    /// trapezoid, hence the cut arrays. Degrees: T = min, I = max, F = max over `items`.
    /// Errors when `items` is empty or `grid` is 0.
    pub fn max_alpha_grid(items: &[Svtnn], grid: usize) -> Result<AlphaCuts, SvtnnError> {
        let (first, rest) = items.split_first().ok_or(SvtnnError::Empty {
            operation: "max_alpha_grid",
        })?;
        let mut acc = AlphaCuts::from_svtnn(first, grid)?;
        for x in rest {
            acc = acc.max(&AlphaCuts::from_svtnn(x, grid)?)?;
        }
        Ok(acc)
    }

    fn with_joined_degrees(&self, a: [f64; 4], other: &Svtnn) -> Svtnn {
        Svtnn {
            a,
            t: self.t.min(other.t),
            i: self.i.max(other.i),
            f: self.f.max(other.f),
        }
    }
}

/// A fuzzy quantity held as cuts of its unit-height shape on a uniform grid, plus T, I, F.
///
/// Level k is `k / grid` for k = 0..=grid; `lower\[k\]` and `upper\[k\]` are the cut's ends.
/// Closed under [`AlphaCuts::max`] and [`AlphaCuts::add`], which are exact cut-wise, so a whole
/// forward pass (EF = max over predecessors + own duration) stays exact at the grid levels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlphaCuts {
    /// The levels 0, 1/grid, …, 1.
    pub levels: Vec<f64>,
    /// Lower cut ends, non-decreasing in the level.
    pub lower: Vec<f64>,
    /// Upper cut ends, non-increasing in the level.
    pub upper: Vec<f64>,
    /// Truth degree (min over the operands).
    pub t: f64,
    /// Indeterminacy degree (max over the operands).
    pub i: f64,
    /// Falsity degree (max over the operands).
    pub f: f64,
}

impl AlphaCuts {
    /// The cuts of one number's shape at `grid + 1` levels; errors when `grid` is 0.
    pub fn from_svtnn(x: &Svtnn, grid: usize) -> Result<AlphaCuts, SvtnnError> {
        if grid == 0 {
            return Err(SvtnnError::Grid {
                expected: 1,
                found: 0,
            });
        }
        let levels: Vec<f64> = (0..=grid).map(|k| k as f64 / grid as f64).collect();
        let (lower, upper) = levels
            .iter()
            .map(|&h| x.shape_cut(h))
            .map(|[l, u]| (l, u))
            .unzip();
        Ok(AlphaCuts {
            levels,
            lower,
            upper,
            t: x.t,
            i: x.i,
            f: x.f,
        })
    }

    /// The number of grid steps (levels minus one).
    pub fn grid(&self) -> usize {
        self.levels.len().saturating_sub(1)
    }

    /// The cut `[lower, upper]` at level index `k`, or `None` past the last level.
    pub fn cut(&self, k: usize) -> Option<[f64; 2]> {
        Some([*self.lower.get(k)?, *self.upper.get(k)?])
    }

    /// Exact cut-wise max (see [`Svtnn::max_alpha_grid`]); errors when the grids differ.
    pub fn max(&self, other: &AlphaCuts) -> Result<AlphaCuts, SvtnnError> {
        self.zip_with(other, f64::max)
    }

    /// Exact cut-wise sum (interval addition at each level); errors when the grids differ.
    pub fn add(&self, other: &AlphaCuts) -> Result<AlphaCuts, SvtnnError> {
        self.zip_with(other, |x, y| x + y)
    }

    /// Adds one number's shape cuts, e.g. a task's own duration after the join of its
    /// predecessors.
    pub fn add_svtnn(&self, x: &Svtnn) -> AlphaCuts {
        let lower = self
            .levels
            .iter()
            .zip(&self.lower)
            .map(|(&h, l)| l + x.shape_cut(h)[0]);
        let upper = self
            .levels
            .iter()
            .zip(&self.upper)
            .map(|(&h, u)| u + x.shape_cut(h)[1]);
        AlphaCuts {
            levels: self.levels.clone(),
            lower: lower.collect(),
            upper: upper.collect(),
            t: self.t.min(x.t),
            i: self.i.max(x.i),
            f: self.f.max(x.f),
        }
    }

    fn zip_with(
        &self,
        other: &AlphaCuts,
        op: impl Fn(f64, f64) -> f64,
    ) -> Result<AlphaCuts, SvtnnError> {
        if self.levels.len() != other.levels.len() {
            return Err(SvtnnError::Grid {
                expected: self.grid(),
                found: other.grid(),
            });
        }
        let pair = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(&x, &y)| op(x, y)).collect();
        Ok(AlphaCuts {
            levels: self.levels.clone(),
            lower: pair(&self.lower, &other.lower),
            upper: pair(&self.upper, &other.upper),
            t: self.t.min(other.t),
            i: self.i.max(other.i),
            f: self.f.max(other.f),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sv(a: [f64; 4], t: f64, i: f64, f: f64) -> Svtnn {
        Svtnn::new(a, t, i, f).unwrap()
    }

    fn ref_a() -> Svtnn {
        sv([30.0, 40.0, 50.0, 70.0], 0.8, 0.2, 0.1)
    }

    fn ref_b() -> Svtnn {
        sv([35.0, 38.0, 45.0, 60.0], 0.7, 0.3, 0.2)
    }

    fn ref_c() -> Svtnn {
        sv([10.0, 12.0, 12.0, 15.0], 0.9, 0.1, 0.05)
    }

    fn close(x: f64, y: f64) -> bool {
        (x - y).abs() <= 1e-9 * (1.0 + x.abs().max(y.abs()))
    }

    fn check(got: Svtnn, a: [f64; 4], t: f64, i: f64, f: f64) {
        let ok = (0..4).all(|k| close(got.a[k], a[k]))
            && close(got.t, t)
            && close(got.i, i)
            && close(got.f, f);
        assert!(ok, "got {got:?}, expected {a:?} {t} {i} {f}");
    }

    #[test]
    fn reference_arithmetic_vectors() {
        // svtnn-math.md §4.2 "Arithmetic" (Deli rows and vertex max).
        let (a, b, c) = (ref_a(), ref_b(), ref_c());
        check(a.add(&b), [65.0, 78.0, 95.0, 130.0], 0.7, 0.3, 0.2);
        check(a.sub(&b), [-30.0, -5.0, 12.0, 35.0], 0.7, 0.3, 0.2);
        check(
            a.scale(2.0).unwrap(),
            [60.0, 80.0, 100.0, 140.0],
            0.8,
            0.2,
            0.1,
        );
        check(a.max_vertex(&b), [35.0, 40.0, 50.0, 70.0], 0.7, 0.3, 0.2);
        check(
            a.max_vertex(&b).add(&c),
            [45.0, 52.0, 62.0, 85.0],
            0.7,
            0.3,
            0.2,
        );
    }

    #[test]
    fn public_docs_vector() {
        // svtnn-math.md §4.1, Nokia fuzzy-set docs.
        let t1 = sv([1.0, 3.0, 8.0, 10.0], 1.0, 0.0, 0.0);
        let t2 = sv([2.0, 5.0, 7.0, 8.0], 1.0, 0.0, 0.0);
        assert_eq!(t1.add(&t2).a, [3.0, 8.0, 15.0, 18.0]);
        assert_eq!(t1.sub(&t2).a, [-7.0, -4.0, 3.0, 8.0]);
    }

    #[test]
    fn scale_rejects_bad_factors() {
        for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(ref_a().scale(k), Err(SvtnnError::BadScale { .. })),
                "{k}"
            );
        }
    }

    #[test]
    fn reference_exact_vs_vertex_max() {
        // svtnn-math.md §4.2, "Exact vs vertex max" table, grid of 4 gives 0, .25, .5, .75, 1.
        let cuts = Svtnn::max_alpha_grid(&[ref_a(), ref_b()], 4).unwrap();
        let exact = [
            [35.0, 70.0],
            [35.75, 65.0],
            [36.5, 60.0],
            [37.5, 55.0],
            [40.0, 50.0],
        ];
        let vertex = [
            [35.0, 70.0],
            [36.25, 65.0],
            [37.5, 60.0],
            [38.75, 55.0],
            [40.0, 50.0],
        ];
        let vm = ref_a().max_vertex(&ref_b());
        for k in 0..5 {
            let [l, u] = cuts.cut(k).unwrap();
            assert!(
                close(l, exact[k][0]) && close(u, exact[k][1]),
                "exact at {k}"
            );
            let [vl, vu] = vm.shape_cut(cuts.levels[k]);
            assert!(
                close(vl, vertex[k][0]) && close(vu, vertex[k][1]),
                "vertex at {k}"
            );
        }
        assert_eq!((cuts.t, cuts.i, cuts.f), (0.7, 0.3, 0.2));
        // The crossing level 5/7 from the same table.
        let seven = Svtnn::max_alpha_grid(&[ref_a(), ref_b()], 7).unwrap();
        let [l, u] = seven.cut(5).unwrap();
        assert!(close(l, 37.142857142857146) && close(u, 55.714285714285715));
        assert!(close(vm.shape_cut(5.0 / 7.0)[0], 38.57142857142857));
    }

    #[test]
    fn reference_forward_pass() {
        // svtnn-math.md §4.2, "Forward pass for S->{A,B}->C".
        let ef = Svtnn::max_alpha_grid(&[ref_a(), ref_b()], 4)
            .unwrap()
            .add_svtnn(&ref_c());
        let exact = [
            [45.0, 85.0],
            [46.25, 79.25],
            [47.5, 73.5],
            [49.0, 67.75],
            [52.0, 62.0],
        ];
        for (k, [lo, hi]) in exact.into_iter().enumerate() {
            let [l, u] = ef.cut(k).unwrap();
            assert!(close(l, lo) && close(u, hi), "level {k}: [{l}, {u}]");
        }
        let vertex = ref_a().max_vertex(&ref_b()).add(&ref_c());
        let approx = [[46.75, 79.25], [48.5, 73.5], [50.25, 67.75]];
        for (k, [lo, hi]) in approx.into_iter().enumerate() {
            let [l, u] = vertex.shape_cut(0.25 * (k + 1) as f64);
            assert!(close(l, lo) && close(u, hi));
        }
    }

    #[test]
    fn grid_errors() {
        assert!(matches!(
            Svtnn::max_alpha_grid(&[], 4),
            Err(SvtnnError::Empty { .. })
        ));
        assert!(matches!(
            Svtnn::max_alpha_grid(&[ref_a()], 0),
            Err(SvtnnError::Grid { .. })
        ));
        let g4 = AlphaCuts::from_svtnn(&ref_a(), 4).unwrap();
        let g5 = AlphaCuts::from_svtnn(&ref_a(), 5).unwrap();
        assert!(g4.add(&g5).is_err());
        assert_eq!(g4.grid(), 4);
        assert!(g4.cut(5).is_none());
    }

    use crate::svtnn::testing::arb_svtnn;

    fn rel_close(x: &Svtnn, y: &Svtnn) -> bool {
        let near = |p: f64, q: f64| (p - q).abs() <= 1e-9 * p.abs().max(q.abs()).max(1.0);
        (0..4).all(|k| near(x.a[k], y.a[k])) && x.t == y.t && x.i == y.i && x.f == y.f
    }

    proptest! {
        #[test]
        fn add_commutes_and_associates(x in arb_svtnn(), y in arb_svtnn(), z in arb_svtnn()) {
            prop_assert!(rel_close(&x.add(&y), &y.add(&x)));
            prop_assert!(rel_close(&x.add(&y).add(&z), &x.add(&y.add(&z))));
        }

        #[test]
        fn scale_is_linear(x in arb_svtnn(), y in arb_svtnn(), k in 0.01..100.0f64, m in 0.01..100.0f64) {
            let lhs = x.add(&y).scale(k).unwrap();
            let rhs = x.scale(k).unwrap().add(&y.scale(k).unwrap());
            prop_assert!(rel_close(&lhs, &rhs));
            let twice = x.scale(k).unwrap().scale(m).unwrap();
            prop_assert!(rel_close(&twice, &x.scale(k * m).unwrap()));
            // (k + m)x = kx + mx holds for vertices; degrees are equal, so Deli's min/max keep them.
            let split = x.scale(k).unwrap().add(&x.scale(m).unwrap());
            prop_assert!(rel_close(&x.scale(k + m).unwrap(), &split));
        }

        #[test]
        fn add_stays_valid(x in arb_svtnn(), y in arb_svtnn()) {
            for r in [x.add(&y), x.sub(&y), x.max_vertex(&y)] {
                prop_assert!(Svtnn::new(r.a, r.t, r.i, r.f).is_ok());
            }
        }

        #[test]
        fn vertex_max_dominates_operands_and_exact(x in arb_svtnn(), y in arb_svtnn()) {
            let m = x.max_vertex(&y);
            let exact = Svtnn::max_alpha_grid(&[x, y], 10).unwrap();
            for (k, &h) in exact.levels.iter().enumerate() {
                let [ml, mu] = m.shape_cut(h);
                for op in [x, y] {
                    let [ol, ou] = op.shape_cut(h);
                    prop_assert!(ml >= ol - 1e-9 && mu >= ou - 1e-9);
                }
                prop_assert!(ml >= exact.lower[k] - 1e-9 && mu >= exact.upper[k] - 1e-9);
            }
        }

        #[test]
        fn exact_max_equals_vertex_max_at_0_and_1(items in proptest::collection::vec(arb_svtnn(), 1..6)) {
            let exact = Svtnn::max_alpha_grid(&items, 8).unwrap();
            let vm = items[1..].iter().fold(items[0], |acc, x| acc.max_vertex(x));
            prop_assert_eq!(exact.cut(0).unwrap(), vm.shape_cut(0.0));
            prop_assert_eq!(exact.cut(8).unwrap(), vm.shape_cut(1.0));
            prop_assert_eq!((exact.t, exact.i, exact.f), (vm.t, vm.i, vm.f));
        }
    }
}
