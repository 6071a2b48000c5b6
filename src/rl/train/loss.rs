//! The PPO loss's terms as training reports them, shared by burn's gradient (`ppo`) and the
//! host's (`host_grad`), so both engines hand the update the same statistics.

/// The loss's terms: means over the states of a minibatch, or over an iteration's minibatch
/// updates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossStats {
    /// Clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss (mean squared error).
    pub value_loss: f64,
    /// Entropy of the masked action distribution.
    pub entropy: f64,
    /// Approximate KL divergence old → new, mean(log π_old − log π_new).
    pub approx_kl: f64,
    /// Share of transitions whose ratio left [1 − ε, 1 + ε].
    pub clip_fraction: f64,
}

impl LossStats {
    /// Adds `s` term by term (for means over several).
    pub fn add(&mut self, s: &LossStats) {
        self.policy_loss += s.policy_loss;
        self.value_loss += s.value_loss;
        self.entropy += s.entropy;
        self.approx_kl += s.approx_kl;
        self.clip_fraction += s.clip_fraction;
    }
}
