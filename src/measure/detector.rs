use super::Histogram;
use crate::model::Road;

/// Which bonds are watched. Bond `j` joins site `j` to site `j + 1`; a vehicle
/// passes the detector at site `j` when it leaves `j` or jumps over it, which
/// is exactly when it crosses bond `j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DetectorMode {
    /// One detector at this site.
    Site(u32),
    /// A detector at every site, headways pooled: by translation invariance
    /// the same distribution with `L` times the samples.
    All,
}

impl std::fmt::Display for DetectorMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DetectorMode::Site(j) => write!(f, "site {j}"),
            DetectorMode::All => write!(f, "all bonds"),
        }
    }
}

/// Records, for each watched bond, the step of its last crossing, and adds
/// the time since then to a histogram at every new crossing. It also counts
/// the vehicle moves, so the flow `J` is measured over the same steps.
#[derive(Debug, Clone)]
pub struct Detector {
    mode: DetectorMode,
    /// Step of the last crossing per bond (0: none yet). Clock values are
    /// the detector's own, starting at 1 with its first step.
    last: Vec<u32>,
    clock: u32,
    hist: Histogram,
    moves: u64,
    steps: u64,
}

impl Detector {
    /// A detector for a ring of `length` sites. A `Site` index beyond the
    /// ring is reduced modulo the length.
    pub fn new(mode: DetectorMode, length: u32) -> Detector {
        let (mode, bonds) = match mode {
            DetectorMode::Site(j) => (DetectorMode::Site(j % length), 1),
            DetectorMode::All => (DetectorMode::All, length as usize),
        };
        Detector {
            mode,
            last: vec![0; bonds],
            clock: 0,
            hist: Histogram::new(),
            moves: 0,
            steps: 0,
        }
    }

    pub fn mode(&self) -> DetectorMode {
        self.mode
    }
    pub fn histogram(&self) -> &Histogram {
        &self.hist
    }
    /// Time steps measured so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Measured flow: vehicle moves per site per step, i.e. mean speed × density,
    /// which equals the crossing rate of any one bond on average.
    pub fn flow(&self, length: u32) -> Option<f64> {
        (self.steps > 0).then(|| self.moves as f64 / (self.steps as f64 * length as f64))
    }

    /// Runs `steps` time steps of `road`, recording every crossing. Once the
    /// detector clock would wrap (after ~4·10^9 steps) it stops recording.
    pub fn run(&mut self, road: &mut Road, steps: u64) {
        let l = road.params().length();
        for _ in 0..steps {
            if self.clock == u32::MAX {
                road.step();
                continue;
            }
            self.clock += 1;
            self.steps += 1;
            let now = self.clock;
            let hist = &mut self.hist;
            let last = &mut self.last;
            let mut moves = 0u64;
            match self.mode {
                DetectorMode::All => road.step_with(|x, v| {
                    moves += v as u64;
                    let mut b = x;
                    for _ in 0..v {
                        let prev = std::mem::replace(&mut last[b as usize], now);
                        if prev != 0 {
                            hist.add(now - prev);
                        }
                        b += 1;
                        if b == l {
                            b = 0;
                        }
                    }
                }),
                DetectorMode::Site(j) => road.step_with(|x, v| {
                    moves += v as u64;
                    // Crosses bond j iff j is among x, x+1, …, x+v-1 (mod L).
                    let mut k = j.wrapping_sub(x);
                    if k >= l {
                        k = k.wrapping_add(l);
                    }
                    if k < v as u32 {
                        let prev = std::mem::replace(&mut last[0], now);
                        if prev != 0 {
                            hist.add(now - prev);
                        }
                    }
                }),
            }
            self.moves += moves;
        }
    }

    /// Forgets every headway and the flow, keeping the road as it is. The
    /// first crossing of each bond after this starts a new headway.
    pub fn clear(&mut self) {
        self.last.fill(0);
        self.clock = 0;
        self.hist = Histogram::new();
        self.moves = 0;
        self.steps = 0;
    }
}
