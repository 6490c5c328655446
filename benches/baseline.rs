//! The straightforward NS implementation the fast engine is measured
//! against: vehicle-oriented, one `u64` draw per vehicle per step, the gap
//! by modulo, a per-bond last-crossing array and a plain histogram. It is
//! what one writes first, and it is correct (the same rules, 1-2-3-4);
//! wrap-around by comparison rather than `%`, which would make it slower.

use rand::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Runs `steps` steps on a ring of `l` sites with `n` vehicles at random
/// distinct sites, recording headways at every bond; returns the histogram.
pub fn run(l: usize, n: usize, vmax: u32, p: f64, steps: u64, seed: u64) -> Vec<u64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    // Random distinct sites: selection sampling, as the engine does.
    let mut pos = Vec::with_capacity(n);
    for site in 0..l {
        let left = n - pos.len();
        if left == 0 {
            break;
        }
        if (rng.next_u64() % (l - site) as u64) < left as u64 {
            pos.push(site);
        }
    }
    let mut vel = vec![0u32; n];
    let threshold = (p * u64::MAX as f64) as u64;
    let mut last = vec![u64::MAX; l];
    let mut hist = vec![0u64; 1024];
    for t in 0..steps {
        let first = pos[0];
        for i in 0..n {
            let ahead = if i + 1 < n { pos[i + 1] } else { first };
            let gap = (if ahead > pos[i] {
                ahead - pos[i] - 1
            } else {
                ahead + l - pos[i] - 1
            }) as u32;
            let mut v = (vel[i] + 1).min(vmax).min(gap);
            let r = rng.next_u64();
            if v > 0 && r < threshold {
                v -= 1;
            }
            for k in 0..v as usize {
                let b = if pos[i] + k >= l {
                    pos[i] + k - l
                } else {
                    pos[i] + k
                };
                if last[b] != u64::MAX {
                    hist[((t - last[b]) as usize).min(1023)] += 1;
                }
                last[b] = t;
            }
            pos[i] = if pos[i] + v as usize >= l {
                pos[i] + v as usize - l
            } else {
                pos[i] + v as usize
            };
            vel[i] = v;
        }
    }
    hist
}
