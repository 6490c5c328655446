//! The stationary vector: the one closed class of the states reached, its
//! period, and power iteration to a fixed point with an error estimate.

use super::build::Transitions;
use super::space::ChainError;

/// The iteration stops once a step changes the vector by less than this
/// (in total variation, Σ|Δπ|) and the distance to the fixed point it
/// implies, from the observed rate of contraction, is as small.
pub(super) const TOLERANCE: f64 = 1e-14;

/// A solve that ends (at its rounding floor) with an estimated distance to
/// the fixed point above this is refused: the chain mixes too slowly for
/// its stationary law to be computed to this accuracy in f64.
const ACCEPT: f64 = 1e-11;

/// At most this many transitions are applied for one chain (iterations ×
/// transitions of the solve, then steps × transitions of its headway law),
/// about 8 s at the 4 ns a transition takes on the largest chains.
pub(super) const WORK_LIMIT: u64 = 2_000_000_000;

/// The transposed graph: the states with a transition into state `s` are
/// `from[k]` for `k` in `start[s]..start[s + 1]`.
struct Predecessors {
    start: Vec<usize>,
    from: Vec<u32>,
}

fn predecessors(t: &Transitions) -> Predecessors {
    let n = t.states();
    let mut start = vec![0usize; n + 1];
    for &to in &t.to {
        start[(to) as usize + 1] += 1;
    }
    for s in 0..n {
        start[s + 1] += start[s];
    }
    let mut fill = start.clone();
    let mut from = vec![0u32; t.to.len()];
    for s in 0..n {
        for k in t.row(s) {
            let to = (t.to[k]) as usize;
            from[fill[to]] = s as u32;
            fill[to] += 1;
        }
    }
    Predecessors { start, from }
}

/// Whether every state leads to one of `targets`.
fn all_lead_to(t: &Transitions, targets: &[bool]) -> bool {
    let pred = predecessors(t);
    let mut seen = targets.to_vec();
    let mut queue: Vec<usize> = (0..seen.len()).filter(|&s| seen[s]).collect();
    while let Some(s) = queue.pop() {
        for &f in &pred.from[pred.start[s]..pred.start[s + 1]] {
            if !std::mem::replace(&mut seen[f as usize], true) {
                queue.push(f as usize);
            }
        }
    }
    seen.iter().all(|&x| x)
}

/// One closed strongly connected class (a sink of the graph of classes):
/// the first class Tarjan's algorithm completes, from state 0.
fn sink_class(t: &Transitions) -> Vec<bool> {
    let n = t.states();
    const NONE: u32 = u32::MAX;
    let (mut index, mut low) = (vec![NONE; n], vec![0u32; n]);
    let mut on_stack = vec![false; n];
    let (mut stack, mut calls) = (Vec::new(), vec![(0usize, t.start[0])]);
    let mut next = 0u32;
    index[0] = 0;
    low[0] = 0;
    stack.push(0);
    on_stack[0] = true;
    while let Some(&mut (s, ref mut k)) = calls.last_mut() {
        if *k < t.start[s + 1] {
            let to = (t.to[*k]) as usize;
            *k += 1;
            if index[to] == NONE {
                next += 1;
                index[to] = next;
                low[to] = next;
                stack.push(to);
                on_stack[to] = true;
                calls.push((to, t.start[to]));
            } else if on_stack[to] {
                low[s] = low[s].min(index[to]);
            }
            continue;
        }
        calls.pop();
        if let Some(&(parent, _)) = calls.last() {
            low[parent] = low[parent].min(low[s]);
        }
        if low[s] == index[s] {
            // The first class completed has no edge to another class.
            let mut class = vec![false; n];
            while let Some(v) = stack.pop() {
                class[v] = true;
                if v == s {
                    break;
                }
            }
            return class;
        }
    }
    unreachable!("state 0 belongs to a class")
}

/// The chain's one closed class: `None` when every state leads back to
/// the first one (the jam), the usual case, so that all are recurrent;
/// else the states of one closed class found by Tarjan's algorithm, if
/// every state leads to it; an error when the states reached hold several
/// closed classes (no unique stationary law).
pub(super) fn closed_class(t: &Transitions) -> Result<Option<Vec<bool>>, ChainError> {
    let mut first = vec![false; t.states()];
    first[0] = true;
    if all_lead_to(t, &first) {
        return Ok(None);
    }
    let class = sink_class(t);
    if !all_lead_to(t, &class) {
        return Err(ChainError::SeveralClasses);
    }
    Ok(Some(class))
}

/// The period of an irreducible chain: the gcd of `level(s) + 1 − level(s′)`
/// over its transitions, with levels from a breadth-first search.
pub(super) fn period(t: &Transitions) -> u64 {
    let mut level = vec![u64::MAX; t.states()];
    level[0] = 0;
    let mut queue = std::collections::VecDeque::from([0usize]);
    while let Some(s) = queue.pop_front() {
        for k in t.row(s) {
            let to = (t.to[k]) as usize;
            if level[to] == u64::MAX {
                level[to] = level[s] + 1;
                queue.push_back(to);
            }
        }
    }
    let gcd = |mut a: u64, mut b: u64| {
        while b > 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    (0..t.states()).fold(0, |g, s| {
        t.row(s).fold(g, |g, k| {
            let to = (t.to[k]) as usize;
            gcd(g, (level[s] + 1).abs_diff(level[to]))
        })
    })
}

/// `y = x·P` (rows of `t`, pushed to their targets).
pub(super) fn apply(t: &Transitions, x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for (s, &xs) in x.iter().enumerate() {
        if xs == 0.0 {
            continue;
        }
        for k in t.row(s) {
            y[(t.to[k]) as usize] += xs * t.weight[k];
        }
    }
}

/// How a geometric iteration converges: successive changes `δ_k`, the rate
/// `ρ` at which they shrink (estimated while they are well above the
/// rounding floor), and from them the distance still to go,
/// `δ_k·ρ/(1 − ρ)`.
#[derive(Debug, Clone, Default)]
pub(super) struct Convergence {
    last: Option<f64>,
    /// The largest ratio `δ_k/δ_{k−1}` of the last few steps.
    rate: Option<f64>,
    recent: std::collections::VecDeque<f64>,
    /// Steps since the change last reached a new minimum.
    stalled: u32,
    smallest: f64,
}

/// What [`Convergence::step`] concludes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Verdict {
    Continue,
    /// Converged, with this estimated distance to the fixed point.
    Done(f64),
    /// The change no longer shrinks (rounding) while still this far off.
    Stuck(f64),
}

impl Convergence {
    pub(super) fn new() -> Convergence {
        Convergence {
            smallest: f64::INFINITY,
            ..Convergence::default()
        }
    }

    pub(super) fn step(&mut self, delta: f64, tolerance: f64) -> Verdict {
        if let Some(last) = self.last.filter(|&l| l > 0.0 && delta > 1e3 * tolerance) {
            self.recent.push_back(delta / last);
            if self.recent.len() > 8 {
                self.recent.pop_front();
            }
            self.rate = self.recent.iter().copied().reduce(f64::max);
        }
        self.last = Some(delta);
        if delta < self.smallest {
            self.smallest = delta;
            self.stalled = 0;
        } else {
            self.stalled += 1;
        }
        let to_go = match self.rate {
            Some(r) if r < 1.0 => delta * r / (1.0 - r),
            _ => f64::INFINITY,
        };
        if delta == 0.0 || (delta <= tolerance && to_go <= tolerance) {
            Verdict::Done(to_go.min(tolerance))
        } else if self.stalled > 50 {
            Verdict::Stuck(to_go.max(delta))
        } else {
            Verdict::Continue
        }
    }
}

/// The stationary vector, and how it was reached.
#[derive(Debug, Clone)]
pub(super) struct Stationary {
    pub(super) pi: Vec<f64>,
    pub(super) iterations: u64,
    /// Transitions applied (iterations × transitions).
    pub(super) work: u64,
    /// Estimated distance Σ|π − π_exact| when the iteration stopped.
    pub(super) error: f64,
    /// Σ|π·P − π| of the vector returned.
    pub(super) residual: f64,
}

/// Power iteration from the uniform vector on `x ← x·P`, or on the lazy
/// chain `x ← (x + x·P)/2` (the same stationary vector, aperiodic) when
/// the chain is periodic, until [`Convergence`] says done.
pub(super) fn stationary(t: &Transitions, periodic: bool) -> Result<Stationary, ChainError> {
    let n = t.states();
    let mut x = vec![1.0 / n as f64; n];
    let mut y = vec![0.0; n];
    let mut watch = Convergence::new();
    // Half the budget at most, so that 100 steps of the law always fit.
    let most = (WORK_LIMIT / 2 / t.to.len().max(1) as u64).max(100);
    for iterations in 1..=most {
        apply(t, &x, &mut y);
        if periodic {
            y.iter_mut().zip(&x).for_each(|(y, x)| *y = 0.5 * (*y + x));
        }
        // Renormalised against drift by rounding.
        let sum: f64 = y.iter().sum();
        y.iter_mut().for_each(|v| *v /= sum);
        let delta: f64 = x.iter().zip(&y).map(|(a, b)| (a - b).abs()).sum();
        std::mem::swap(&mut x, &mut y);
        let error = match watch.step(delta, TOLERANCE) {
            Verdict::Continue => continue,
            Verdict::Done(e) => e,
            Verdict::Stuck(e) if e <= ACCEPT => e,
            Verdict::Stuck(e) => return Err(ChainError::SlowMixing { error: e }),
        };
        apply(t, &x, &mut y);
        let residual = x.iter().zip(&y).map(|(a, b)| (a - b).abs()).sum();
        return Ok(Stationary {
            pi: x,
            iterations,
            work: iterations * t.to.len() as u64,
            error,
            residual,
        });
    }
    Err(ChainError::SlowMixing {
        error: watch.last.unwrap_or(f64::INFINITY),
    })
}
