//! The exact stationary state of a tiny ring, for NS at any Vmax and for
//! VDR: the stationary vector of the Markov chain of one parallel update,
//! and from it the time-headway law at a bond, the flow and the gap law.
//!
//! **The chain.** A state is the ring's configuration after a step: the
//! sites of the N vehicles and their speeds (vehicles are interchangeable:
//! each brakes on its own independent draw, so which one is which does not
//! matter to any law). One step is exactly [`crate::model::Road`]'s rule:
//! each vehicle accelerates to `min(v + 1, Vmax, gap)` (gaps before the
//! step), then, if it can move, brakes by one with probability `p`, or for
//! VDR with `p0` when it was at rest at the start of the step, independently
//! of the others; so a state with `k` vehicles able to move has `2^k`
//! successors with probabilities `Π p_i` or `(1 − p_i)`. (The engine brakes
//! with probability `round(p·2³²)/2³²`, within 2⁻³³ of `p`.) Speeds enter
//! the next step only through `min(v + 1, Vmax)` and, for VDR, through
//! `v = 0`, so `Vmax − 1` and `Vmax` are kept as one speed (for NS with
//! Vmax = 1 the state is the positions alone), and no speed exceeds the
//! `M = L − N` empty sites.
//!
//! **The states** are those reached breadth first from the compact jam at
//! rest. For `0 < p < 1` (and VDR's `p0 < 1`) the jam can be reached again
//! from every state (vehicles keep braking, catch up and stop behind each
//! other), so these are the one closed class and the stationary law is
//! unique; the solver checks it (the states that lead back to the start, or
//! else one closed class found by Tarjan's algorithm that every state leads
//! to) and refuses a chain with several. `p = 0` (deterministic: a run keeps
//! the gaps it starts with), `p = 1` and VDR's `p0 = 1` (a vehicle at rest
//! never starts, and every start is at rest) have no unique law from an
//! arbitrary start and are refused before any work, as
//! [`super::NoTheory`] says. The state space is counted first, without
//! visiting it ([`state_space`]), and a ring above [`STATE_LIMIT`] is
//! refused with its count.
//!
//! **The solve.** Power iteration from the uniform vector, on `x ← x·P`, or
//! on `x ← (x + x·P)/2` if the chain is periodic (the period is the gcd of
//! the level differences of a breadth-first search), until a step changes
//! the vector by less than 10⁻¹⁴ in Σ|Δπ| and the distance still to go,
//! estimated from the observed rate of contraction, is as small; then the
//! residual Σ|π·P − π| is computed. A chain that mixes so slowly (p near 0
//! or 1 on the largest rings) that rounding stops it further than 10⁻¹¹
//! from its fixed point is refused rather than answered inexactly.
//!
//! **The laws.** The flow is the rate of crossings of bond 0 (site 0 to
//! site 1: a vehicle leaving site 0 or passing it), `J = Σ_s π(s) P(s
//! crosses)`, the same at every bond. The state just after a crossing has
//! the law `ν₀(s′) ∝ Σ_s π(s) P(s → s′, crossing)`, and the headway (in
//! whole steps, as the step detector counts it: the difference of the
//! steps of two successive crossings) has `P(t) = ν₀ Q^{t−1} c`, with `Q`
//! the transitions without a crossing and `c` the probability of one. It is
//! propagated step by step; once the propagated vector, normalised, stops
//! changing (the quasi-stationary state of `Q`, to 10⁻¹⁴), `P(t)` decays
//! geometrically at the rate observed and is continued so. The gap law is
//! that of a vehicle picked at random in the stationary state, as
//! `ns-tui gaps` counts it.

mod build;
mod configs;
mod solve;
mod space;

pub use space::{ChainError, ChainRule, STATE_LIMIT, SpaceSize, state_space};

use build::Orbits;
use configs::Configurations;
use solve::{Convergence, Verdict};
use std::sync::{Arc, Mutex};

/// The size of a solved chain and how well it was solved.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ChainSize {
    /// Configurations of the closed class (the stationary law's support).
    pub states: u64,
    /// Transitions between them (non-zero entries of the matrix).
    pub transitions: u64,
    /// The same configurations up to rotation: the chain solved.
    pub orbits: u64,
    /// Power iterations to the fixed point.
    pub iterations: u64,
    /// Σ|π·P − π| of the stationary vector (of the orbits).
    pub residual: f64,
    /// The estimated distance Σ|π − π_exact| at which the iteration
    /// stopped (from its rate of contraction).
    pub error: f64,
}

/// A solved chain: its states, transitions and stationary vector.
#[derive(Debug, Clone)]
pub struct Chain {
    rule: ChainRule,
    orbits: Orbits,
    /// The stationary probability of each orbit (spread evenly over its
    /// rotations: the law is invariant under rotation).
    pi: Vec<f64>,
    flow: f64,
    size: ChainSize,
    /// Transitions the solve applied, counted against [`solve::WORK_LIMIT`].
    work: u64,
}

impl Chain {
    /// Builds and solves the chain of `rule` (see the module documentation).
    pub fn solve(rule: &ChainRule) -> Result<Chain, ChainError> {
        let mut orbits = build::reach(rule)?;
        if let Some(class) = solve::closed_class(&orbits.transitions)? {
            orbits = orbits.restrict(&class);
        }
        let configs = Configurations::new(&orbits, rule.length);
        if !configs.connected() {
            return Err(ChainError::SeveralClasses);
        }
        let periodic = solve::period(&orbits.transitions) > 1;
        let st = solve::stationary(&orbits.transitions, periodic)?;
        let t = &orbits.transitions;
        // Crossings per bond per step: the moves of all vehicles over L.
        let flow = (0..t.states())
            .map(|s| {
                let moved: f64 = t
                    .row(s)
                    .map(|k| {
                        let bonds: u32 = orbits.bonds_of(k).iter().map(|w| w.count_ones()).sum();
                        t.weight[k] * bonds as f64
                    })
                    .sum();
                st.pi[s] * moved / rule.length as f64
            })
            .sum();
        let size = ChainSize {
            states: configs.count() as u64,
            transitions: (0..t.states())
                .map(|s| t.row(s).len() as u64 * orbits.period[s] as u64)
                .sum(),
            orbits: t.states() as u64,
            iterations: st.iterations,
            residual: st.residual,
            error: st.error,
        };
        Ok(Chain {
            rule: *rule,
            orbits,
            pi: st.pi,
            flow,
            size,
            work: st.work,
        })
    }

    pub fn rule(&self) -> &ChainRule {
        &self.rule
    }
    pub fn size(&self) -> ChainSize {
        self.size
    }
    /// The flow: crossings of a bond per step, the mean of `Σ_i v_i / L`.
    pub fn flow(&self) -> f64 {
        self.flow
    }

    /// Every configuration of the closed class with its stationary
    /// probability: the vehicles' sites in increasing order and their kept
    /// speeds (`min(v, Vmax − 1)` for NS, the same raised to 1 for VDR; 0
    /// for NS with Vmax 1).
    pub fn stationary(&self) -> impl Iterator<Item = (Vec<u32>, Vec<u8>, f64)> + '_ {
        let l = self.rule.length;
        let o = &self.orbits;
        (0..o.keys.len()).flat_map(move |s| {
            let (mut x, mut u) = (Vec::new(), Vec::new());
            o.codec.decode(o.keys[s], &mut x, &mut u);
            let pi = self.pi[s] / o.period[s] as f64;
            (0..o.period[s]).map(move |r| {
                let mut y: Vec<(u32, u8)> =
                    x.iter().zip(&u).map(|(&x, &u)| ((x + r) % l, u)).collect();
                y.sort_unstable();
                (
                    y.iter().map(|p| p.0).collect(),
                    y.iter().map(|p| p.1).collect(),
                    pi,
                )
            })
        })
    }

    /// The time-headway law at a bond, `P(t)` for `t = 0..=tmax` (whole
    /// steps, `P(0) = 0`), in the stationary state.
    pub fn headway_law(&self, tmax: u32) -> Result<Vec<f64>, ChainError> {
        let configs = Configurations::new(&self.orbits, self.rule.length);
        let (mut v, _) = configs.after_crossing(&self.pi);
        let mut law = vec![0.0; tmax as usize + 1];
        let mut next = vec![0.0; v.len()];
        let mut watch = Convergence::new();
        let mut mass = 1.0;
        let budget = solve::WORK_LIMIT.saturating_sub(self.work);
        let most = (budget / self.size.transitions.max(1)).max(100);
        for step in 1..law.len() {
            if step as u64 > most {
                return Err(ChainError::LongTail {
                    tmax,
                    steps: most,
                    states: self.size.states,
                });
            }
            law[step] = configs.propagate(&v, &mut next);
            let left: f64 = next.iter().sum();
            if left < 1e-300 {
                break;
            }
            // Normalised, the vector tends to the quasi-stationary state of
            // the chain without crossings; from there P(t) is geometric.
            let delta: f64 = v
                .iter()
                .zip(&next)
                .map(|(a, b)| (a / mass - b / left).abs())
                .sum();
            std::mem::swap(&mut v, &mut next);
            let ratio = left / mass;
            mass = left;
            if let Verdict::Done(_) = watch.step(delta, solve::TOLERANCE) {
                for t in step + 1..law.len() {
                    law[t] = law[t - 1] * ratio;
                }
                break;
            }
        }
        Ok(law)
    }

    /// The gap law: `P(g)` for `g = 0..=gmax` empty sites in front of a
    /// vehicle picked at random, in the stationary state.
    pub fn gap_law(&self, gmax: u32) -> Vec<f64> {
        let (l, n) = (self.rule.length, self.rule.vehicles as usize);
        let o = &self.orbits;
        let mut law = vec![0.0; gmax as usize + 1];
        let (mut x, mut u) = (Vec::new(), Vec::new());
        for (s, &pi) in self.pi.iter().enumerate() {
            o.codec.decode(o.keys[s], &mut x, &mut u);
            for i in 0..n {
                let gap = if n == 1 {
                    l - 1
                } else {
                    (x[(i + 1) % n] + l - x[i] - 1) % l
                };
                if let Some(p) = law.get_mut(gap as usize) {
                    *p += pi / n as f64;
                }
            }
        }
        law
    }
}

/// The last chain solved, so that the laws of one ring (headways, gaps,
/// flow), asked for one after the other, cost one solve.
static LAST: Mutex<Option<Arc<Chain>>> = Mutex::new(None);

/// [`Chain::solve`], or the last chain solved if it had the same rule.
pub fn solved(rule: &ChainRule) -> Result<Arc<Chain>, ChainError> {
    if let Some(c) = LAST
        .lock()
        .ok()
        .and_then(|last| last.as_ref().filter(|c| c.rule == *rule).cloned())
    {
        return Ok(c);
    }
    let chain = Arc::new(Chain::solve(rule)?);
    if let Ok(mut last) = LAST.lock() {
        *last = Some(chain.clone());
    }
    Ok(chain)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Model;

    fn chain(l: u32, n: u32, vmax: u8, p: f64, model: Model) -> Chain {
        Chain::solve(&ChainRule::new(l, n, vmax, p, model).unwrap()).unwrap()
    }

    /// The flow two ways: the mean of Σv/L over the orbits (which needs the
    /// law to be the same at every bond) and the mass crossing bond 0 from
    /// the configurations one by one; and the headway law normalised, with
    /// mean 1/J (Kac), its geometric continuation included.
    #[test]
    fn the_flow_is_the_same_at_every_bond_and_the_mean_headway_is_its_inverse() {
        for (l, n, vmax, p, model) in [
            (12u32, 4u32, 5u8, 0.5, Model::Ns),
            (9, 3, 3, 0.2, Model::Vdr { p0: 0.6 }),
            (10, 5, 2, 0.8, Model::Ns),
            (8, 2, 1, 0.3, Model::Vdr { p0: 0.1 }),
        ] {
            let c = chain(l, n, vmax, p, model);
            let configs = Configurations::new(&c.orbits, l);
            let (_, at_bond_0) = configs.after_crossing(&c.pi);
            assert!(
                (at_bond_0 - c.flow()).abs() < 1e-15,
                "{at_bond_0} vs {}",
                c.flow()
            );
            let law = c.headway_law(5000).unwrap();
            let sum: f64 = law.iter().sum();
            let mean: f64 = law.iter().enumerate().map(|(t, x)| t as f64 * x).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{sum}");
            assert!((mean * c.flow() - 1.0).abs() < 1e-11, "{}", mean * c.flow());
            assert_eq!(law[0], 0.0);
            let size = c.size();
            assert!(
                size.residual < 1e-13 && size.error <= solve::TOLERANCE,
                "{size:?}"
            );
            let total: f64 = c.stationary().map(|s| s.2).sum();
            assert!((total - 1.0).abs() < 1e-13);
            assert_eq!(c.stationary().count() as u64, size.states);
        }
    }

    /// At p0 = p VDR is NS (the rule and the engine say so): the same laws,
    /// although at Vmax 1 VDR keeps the speeds (0 or 1) and NS does not.
    #[test]
    fn vdr_with_p0_equal_to_p_is_ns() {
        let (ns, vdr) = (
            chain(9, 3, 1, 0.35, Model::Ns),
            chain(9, 3, 1, 0.35, Model::Vdr { p0: 0.35 }),
        );
        assert!(vdr.size().states > ns.size().states);
        let (a, b) = (ns.headway_law(60).unwrap(), vdr.headway_law(60).unwrap());
        for t in 0..=60 {
            assert!((a[t] - b[t]).abs() < 1e-13, "t={t}");
        }
        assert!((ns.flow() - vdr.flow()).abs() < 1e-14);
    }

    /// The last chain solved is kept, and only for its own rule.
    #[test]
    fn the_last_chain_is_reused() {
        let rule = ChainRule::new(11, 3, 3, 0.4567, Model::Ns).unwrap();
        let a = solved(&rule).unwrap();
        let b = solved(&rule).unwrap();
        // Another test may have solved another chain in between.
        if Arc::ptr_eq(&a, &b) {
            let other = ChainRule::new(11, 3, 3, 0.4568, Model::Ns).unwrap();
            assert!(!Arc::ptr_eq(&a, &solved(&other).unwrap()));
        }
        assert_eq!(a.rule(), &rule);
    }
}
