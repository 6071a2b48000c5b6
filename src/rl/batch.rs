//! Observations → the tensors of [`Graph`]: within a batch every observation belongs to the same
//! problem, so the structure tensors are built once with batch size 1 and broadcast; the actor
//! sees only the feasible pairs, as a packed edge list (a few per decision, out of n·m).

use burn::prelude::*;
use burn::tensor::TensorData;

use super::features::{Obs, ProblemFeatures, FD, FE, FP, FT};
use super::model::Graph;

/// The problem's structure tensors (adjacencies), batch size 1.
#[derive(Clone, Debug)]
pub struct Structure {
    prec: Tensor<4, Bool>,
    cap: Tensor<4, Bool>,
    cap_t: Tensor<4, Bool>,
}

impl Structure {
    /// Uploads a problem's static graph to `device`.
    pub fn new(f: &ProblemFeatures, device: &Device) -> Structure {
        let (n, m) = (f.n, f.m);
        let mut cap_t = vec![false; n * m];
        for i in 0..n {
            for k in 0..m {
                cap_t[k * n + i] = f.cap[i * m + k];
            }
        }
        Structure {
            prec: Tensor::from_data(TensorData::new(f.prec.clone(), [1, 1, n, n]), device),
            cap: Tensor::from_data(TensorData::new(f.cap.clone(), [1, 1, n, m]), device),
            cap_t: Tensor::from_data(TensorData::new(cap_t, [1, 1, m, n]), device),
        }
    }
}

/// Stacks observations of one problem into a batch graph.
pub fn graph(f: &ProblemFeatures, s: &Structure, obs: &[&Obs], device: &Device) -> Graph {
    let (n, m, b) = (f.n, f.m, obs.len());
    let mut task = Vec::with_capacity(b * n * FT);
    let mut exec = Vec::with_capacity(b * m * FE);
    let mut mask = Vec::with_capacity(b * n * m);
    let (mut index, mut of_task, mut of_exec, mut of_state) = (vec![], vec![], vec![], vec![]);
    let mut pair = Vec::new();
    for (j, o) in obs.iter().enumerate() {
        task.extend_from_slice(&o.task);
        exec.extend_from_slice(&o.exec);
        mask.extend_from_slice(&o.mask);
        for (a, _) in o.mask.iter().enumerate().filter(|(_, &ok)| ok) {
            let (i, k) = (a / m, a % m);
            index.push((j * n * m + a) as i64);
            of_task.push((j * n + i) as i64);
            of_exec.push((j * m + k) as i64);
            of_state.push(j as i64);
            pair.extend_from_slice(&f.pair[a * FP..(a + 1) * FP]);
            pair.extend_from_slice(&o.pair[a * FD..(a + 1) * FD]);
        }
    }
    let p = index.len();
    let int = |v: Vec<i64>| Tensor::<1, Int>::from_data(TensorData::new(v, [p]), device);
    Graph {
        task: Tensor::from_data(TensorData::new(task, [b, n, FT]), device),
        exec: Tensor::from_data(TensorData::new(exec, [b, m, FE]), device),
        pair: Tensor::from_data(TensorData::new(pair, [p, FP + FD]), device),
        pair_index: int(index),
        pair_task: int(of_task),
        pair_exec: int(of_exec),
        pair_state: int(of_state),
        prec: s.prec.clone(),
        cap: s.cap.clone(),
        cap_t: s.cap_t.clone(),
        mask: Tensor::from_data(TensorData::new(mask, [b, n * m]), device),
    }
}
