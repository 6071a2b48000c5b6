//! Observations → the padded-free tensors of [`Graph`]: within a batch every observation belongs
//! to the same problem, so the structure tensors are built once with batch size 1 and broadcast.

use burn::prelude::*;
use burn::tensor::TensorData;

use super::features::{Obs, ProblemFeatures, FE, FP, FT};
use super::model::Graph;

/// The problem's structure tensors (pair features and adjacencies), batch size 1.
#[derive(Clone, Debug)]
pub struct Structure {
    pair: Tensor<4>,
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
            pair: Tensor::from_data(TensorData::new(f.pair.clone(), [1, n, m, FP]), device),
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
    for o in obs {
        task.extend_from_slice(&o.task);
        exec.extend_from_slice(&o.exec);
        mask.extend_from_slice(&o.mask);
    }
    Graph {
        task: Tensor::from_data(TensorData::new(task, [b, n, FT]), device),
        exec: Tensor::from_data(TensorData::new(exec, [b, m, FE]), device),
        pair: s.pair.clone(),
        prec: s.prec.clone(),
        cap: s.cap.clone(),
        cap_t: s.cap_t.clone(),
        mask: Tensor::from_data(TensorData::new(mask, [b, n * m]), device),
    }
}
