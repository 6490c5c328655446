//! Vehicle trajectories: a CSV of samples (vehicle id, time, position along
//! the road, optionally lane and length) and a virtual detector at a chosen
//! position, which a vehicle's **front** crosses when its position, taken
//! linearly between two successive samples, reaches it (whole steps) or
//! leaves it (interpolated: see [`super::Timing`]; the two differ only for
//! a front standing exactly on the detector); its rear when it leaves it.
//!
//! Rows may interleave vehicles in any way (NGSIM and highD list one vehicle
//! after another, SUMO's FCD one time after another) but each vehicle's own
//! rows must be in time order; only each vehicle's last sample is kept.
//! Per lane: a crossing whose two samples are in different lanes is a lane
//! change across the detector, counted and not used; a vehicle whose
//! samples all lie on one side is counted as seen upstream or downstream
//! only. On a ring (`--data-ring`) positions wrap and a vehicle crosses once
//! a lap.

use super::crossings::Crossings;
use super::stream::{Input, Limits, Located};
use super::{DataFile, DataFormat, DataUnit, FormatError, Spec, reason};
use std::collections::{BTreeMap, HashMap};

/// Which point of a vehicle its position is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reference {
    /// The front (NGSIM's `Local_Y`, SUMO's `pos`).
    Front,
    /// The end of its box with the smaller coordinate (highD's `x`): the
    /// rear of a vehicle moving towards larger positions, the front of one
    /// moving the other way.
    LowEdge,
}

/// The columns of a trajectory file and the units of their numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub preset: Option<&'static str>,
    pub id: String,
    pub t: String,
    pub x: String,
    pub lane: Option<String>,
    pub length: Option<String>,
    /// The time column times this is in the file's unit (s or steps).
    pub time_scale: f64,
    /// The position and length columns times this are in metres (or sites).
    pub length_scale: f64,
    pub reference: Reference,
    /// Named by the user: the lane and length columns must then exist (a
    /// preset's are used when the file has them).
    pub explicit: bool,
}

/// The feet in a metre's units.
const FOOT_M: f64 = 0.3048;

/// highD's frame rate.
pub const HIGHD_FPS: f64 = 25.0;

impl Columns {
    /// NGSIM's column names: times in ms, positions in feet.
    pub fn ngsim() -> Columns {
        Columns {
            preset: Some("ngsim"),
            id: "Vehicle_ID".into(),
            t: "Global_Time".into(),
            x: "Local_Y".into(),
            lane: Some("Lane_ID".into()),
            length: Some("v_Length".into()),
            time_scale: 1e-3,
            length_scale: FOOT_M,
            reference: Reference::Front,
            explicit: false,
        }
    }

    /// highD's: frames at `fps`, positions in metres of the box's low edge.
    pub fn highd(fps: f64) -> Columns {
        Columns {
            preset: Some("highd"),
            id: "id".into(),
            t: "frame".into(),
            x: "x".into(),
            lane: Some("laneId".into()),
            length: Some("width".into()),
            time_scale: 1.0 / fps,
            length_scale: 1.0,
            reference: Reference::LowEdge,
            explicit: false,
        }
    }

    /// The names this program's own files use (`id,time,x,lane,length`).
    pub fn plain() -> Columns {
        Columns {
            preset: None,
            id: "id".into(),
            t: "time".into(),
            x: "x".into(),
            lane: Some("lane".into()),
            length: Some("length".into()),
            time_scale: 1.0,
            length_scale: 1.0,
            reference: Reference::Front,
            explicit: false,
        }
    }

    /// `ngsim`, `highd`, or `id=…,t=…,x=…[,lane=…][,length=…]`; `fps`
    /// makes the time column a frame number (highD: 25 unless given).
    pub fn parse(spec: &str, fps: Option<f64>) -> Result<Columns, String> {
        let mut c = match spec.trim() {
            "ngsim" => Columns::ngsim(),
            "highd" => return Ok(Columns::highd(fps.unwrap_or(HIGHD_FPS))),
            list => {
                let mut c = Columns {
                    lane: None,
                    length: None,
                    explicit: true,
                    ..Columns::plain()
                };
                let (mut id, mut t, mut x) = (false, false, false);
                for part in list.split(',') {
                    let Some((key, name)) = part.split_once('=') else {
                        return Err(format!(
                            "{part:?} is not KEY=COLUMN (keys id, t, x, lane, length; or a preset, ngsim or highd)"
                        ));
                    };
                    let name = name.trim().to_string();
                    match key.trim() {
                        "id" => (c.id, id) = (name, true),
                        "t" => (c.t, t) = (name, true),
                        "x" => (c.x, x) = (name, true),
                        "lane" => c.lane = Some(name),
                        "length" => c.length = Some(name),
                        other => {
                            return Err(format!(
                                "unknown key {other:?} (keys id, t, x, lane, length)"
                            ));
                        }
                    }
                }
                if !(id && t && x) {
                    return Err("id=, t= and x= are all needed".into());
                }
                c
            }
        };
        if let Some(f) = fps {
            c.time_scale = 1.0 / f;
        }
        Ok(c)
    }

    /// The columns a header line names, if it is a trajectory file's: NGSIM's,
    /// highD's or this program's own names.
    pub fn guess(header: &str) -> Option<Columns> {
        let names: Vec<&str> = header
            .split(',')
            .map(|s| s.trim().trim_matches('"'))
            .collect();
        let has = |c: &Columns| {
            [&c.id, &c.t, &c.x]
                .iter()
                .all(|n| names.contains(&n.as_str()))
        };
        [
            Columns::ngsim(),
            Columns::highd(HIGHD_FPS),
            Columns::plain(),
        ]
        .into_iter()
        .find(has)
    }
}

/// Whether a header line names a trajectory file's columns.
pub fn looks_like_header(line: &str) -> bool {
    Columns::guess(line).is_some()
}

/// Where the virtual detector is, in the file's unit of length.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Place {
    pub at: Option<f64>,
    /// The length of a ring road: positions wrap at it.
    pub ring: Option<f64>,
}

/// A vehicle's last sample and where it has been.
#[derive(Clone, Copy)]
struct Last {
    t: f64,
    x: f64,
    lane: u32,
    upstream: bool,
    downstream: bool,
    crossed: bool,
    /// The direction of travel of its first move (0 before it moved).
    dir: f64,
}

/// What is counted while reading.
#[derive(Default)]
struct Tally {
    rows: u64,
    duplicates: u64,
    lane_changes: u64,
    reversals: u64,
}

/// The column indices of a header.
struct Index {
    id: usize,
    t: usize,
    x: usize,
    lane: Option<usize>,
    length: Option<usize>,
}

/// Reads a trajectory file's crossings of the detector.
pub fn read(input: &mut Input, spec: &Spec, limits: &Limits) -> Result<DataFile, Located> {
    let head = String::from_utf8_lossy(input.head()).to_string();
    let header = head
        .lines()
        .find(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let cols = match &spec.columns {
        Some(c) => c.clone(),
        None => header.and_then(Columns::guess).ok_or_else(|| {
            Located::At("read as trajectories, but its header line names no vehicle id, time and position columns: name them".into())
        })?,
    };
    if cols.preset.is_some() && cols.length_scale != 1.0 && spec.unit == DataUnit::Steps {
        return Err(FormatError::Bad(
            "its columns are in feet and milliseconds: read it in seconds".into(),
        )
        .into());
    }
    let Some(at) = spec.place.at else {
        return Err(FormatError::NoPlace.into());
    };
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(&mut *input);
    let idx = index(&mut r, &cols)?;
    let mut state = State {
        cols: &cols,
        timing: spec.timing,
        place: Place {
            at: Some(at),
            ..spec.place
        },
        crossings: Crossings::new(limits.crossings),
        vehicles: HashMap::new(),
        last: Vec::new(),
        lanes: HashMap::new(),
        lane_names: Vec::new(),
        tally: Tally::default(),
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
        max_vehicles: limits.vehicles,
    };
    let mut rec = csv::ByteRecord::new();
    loop {
        match r.read_byte_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_error(e)),
        }
        let line = rec.position().map_or(0, |p| p.line());
        state.row(&rec, &idx).map_err(|e| match e {
            Located::At(what) => Located::Line(line, what),
            e => e,
        })?;
    }
    state.finish(spec, at)
}

/// The header's indices of the columns.
fn index<R: std::io::Read>(r: &mut csv::Reader<R>, cols: &Columns) -> Result<Index, Located> {
    let headers = r.headers().map_err(csv_error)?.clone();
    let find = |name: &str| headers.iter().position(|h| h == name);
    let need = |name: &str| {
        find(name).ok_or_else(|| {
            Located::Line(
                1,
                format!(
                    "no column named {name:?} in its header line (columns: {})",
                    crate::echo::names(headers.iter())
                ),
            )
        })
    };
    Ok(Index {
        id: need(&cols.id)?,
        t: need(&cols.t)?,
        x: need(&cols.x)?,
        lane: match &cols.lane {
            Some(l) if cols.explicit => Some(need(l)?),
            Some(l) => find(l),
            None => None,
        },
        length: match &cols.length {
            Some(l) if cols.explicit => Some(need(l)?),
            Some(l) => find(l),
            None => None,
        },
    })
}

fn csv_error(e: csv::Error) -> Located {
    let line = e.position().map(|p| p.line());
    let what = format!("not a CSV record: {e}");
    match (e.into_kind(), line) {
        (csv::ErrorKind::Io(io), _) => Located::Io(io),
        (_, Some(line)) => Located::Line(line, what),
        (_, None) => Located::At(what),
    }
}

/// The reading state.
struct State<'a> {
    cols: &'a Columns,
    timing: super::Timing,
    place: Place,
    crossings: Crossings,
    vehicles: HashMap<Box<[u8]>, u32>,
    last: Vec<Last>,
    lanes: HashMap<Box<[u8]>, u32>,
    lane_names: Vec<String>,
    tally: Tally,
    /// The smallest and largest positions seen.
    lo: f64,
    hi: f64,
    max_vehicles: usize,
}

/// A field as a finite number.
fn number(rec: &csv::ByteRecord, i: usize, what: &str) -> Result<f64, Located> {
    let raw = rec.get(i).unwrap_or(b"");
    let text = std::str::from_utf8(raw).unwrap_or("").trim();
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(Located::At(format!(
            "{what} {:?} is not a finite number",
            text.chars().take(40).collect::<String>()
        ))),
    }
}

impl State<'_> {
    fn row(&mut self, rec: &csv::ByteRecord, idx: &Index) -> Result<(), Located> {
        self.tally.rows += 1;
        let id = rec.get(idx.id).unwrap_or(b"");
        if id.is_empty() {
            return Err(Located::At("an empty vehicle id".into()));
        }
        let t = number(rec, idx.t, "time")? * self.cols.time_scale;
        let x = number(rec, idx.x, "position")? * self.cols.length_scale;
        let len = match idx.length {
            Some(i) => Some(number(rec, i, "length")?.abs() * self.cols.length_scale),
            None => None,
        };
        let lane = match idx.lane {
            Some(i) => self.lane(rec.get(i).unwrap_or(b"")),
            None => self.lane(b""),
        };
        self.lo = self.lo.min(x);
        self.hi = self.hi.max(x);
        let Some(&v) = self.vehicles.get(id) else {
            return self.first_sample(id, t, x, lane);
        };
        let prev = self.last[v as usize];
        if t < prev.t || (t == prev.t && (x != prev.x || lane != prev.lane)) {
            let shown = String::from_utf8_lossy(&id[..id.len().min(40)]).to_string();
            return Err(Located::At(if t < prev.t {
                format!(
                    "vehicle {shown:?} at time {t} after a row at {} (each vehicle's rows must be in time order)",
                    prev.t
                )
            } else {
                format!("vehicle {shown:?} has two rows at time {t} with different positions")
            }));
        }
        if t == prev.t {
            self.tally.duplicates += 1;
            return Ok(());
        }
        // Off a ring a vehicle keeps its direction: a move back (a ring
        // read without its length, a tracking error) crosses nothing.
        let dir = if self.place.ring.is_some() {
            1.0
        } else {
            (x - prev.x).signum()
        };
        let crossed = if dir != 0.0 && prev.dir != 0.0 && dir != prev.dir {
            self.tally.reversals += 1;
            false
        } else {
            self.segment(v, &prev, t, x, lane, len)?
        };
        let (up, down) = self.sides(x);
        let l = &mut self.last[v as usize];
        *l = Last {
            t,
            x,
            lane,
            upstream: prev.upstream || up,
            downstream: prev.downstream || down,
            crossed: prev.crossed || crossed,
            dir: if prev.dir == 0.0 { dir } else { prev.dir },
        };
        Ok(())
    }

    /// A vehicle's first row.
    fn first_sample(&mut self, id: &[u8], t: f64, x: f64, lane: u32) -> Result<(), Located> {
        if self.vehicles.len() >= self.max_vehicles {
            return Err(FormatError::TooMany {
                what: "vehicles",
                cap: self.max_vehicles,
            }
            .into());
        }
        self.vehicles.insert(id.into(), self.last.len() as u32);
        let (up, down) = self.sides(x);
        self.last.push(Last {
            t,
            x,
            lane,
            upstream: up,
            downstream: down,
            crossed: false,
            dir: 0.0,
        });
        Ok(())
    }

    /// The lane index of a lane's name.
    fn lane(&mut self, name: &[u8]) -> u32 {
        if let Some(&l) = self.lanes.get(name) {
            return l;
        }
        let l = self.lane_names.len() as u32;
        self.lanes.insert(name.into(), l);
        let text = String::from_utf8_lossy(&name[..name.len().min(40)]);
        self.lane_names.push(if name.is_empty() {
            "all lanes".into()
        } else {
            format!("lane {text}")
        });
        l
    }

    /// Whether position `x` is upstream and downstream of the detector (on
    /// a ring: within half a lap before it, or after it).
    fn sides(&self, x: f64) -> (bool, bool) {
        let at = self.place.at.unwrap_or(0.0);
        match self.place.ring {
            Some(ring) => {
                let ahead = (at - x).rem_euclid(ring);
                (
                    ahead > 0.0 && ahead <= ring / 2.0,
                    ahead == 0.0 || ahead > ring / 2.0,
                )
            }
            None => (x < at, x >= at),
        }
    }

    /// The crossings of the front and the rear between two samples; whether
    /// the front crossed.
    fn segment(
        &mut self,
        v: u32,
        prev: &Last,
        t: f64,
        x: f64,
        lane: u32,
        len: Option<f64>,
    ) -> Result<bool, Located> {
        let at = self.place.at.unwrap_or(0.0);
        // Travel from the previous sample, along the driving direction.
        let (d, dir) = match self.place.ring {
            Some(ring) => ((x - prev.x).rem_euclid(ring), 1.0),
            None => ((x - prev.x).abs(), (x - prev.x).signum()),
        };
        if d == 0.0 {
            return Ok(false);
        }
        // Where the front was at the previous sample, and how far past it a
        // point of the road at `p` lies along the travel.
        let shift = match (self.cols.reference, len) {
            (Reference::LowEdge, Some(l)) if dir > 0.0 => l,
            _ => 0.0,
        };
        let front0 = prev.x + shift;
        let ring = self.place.ring;
        let offset = |p: f64| match ring {
            Some(ring) => (p - front0).rem_euclid(ring),
            None => (p - front0) * dir,
        };
        let time_at = |o: f64| prev.t + o / d * (t - prev.t);
        let det = self.lane_detector(lane);
        // Whole steps: the front reaching the detector (a crossing in
        // `(t0, t1]`); interpolated: leaving it (`[t0, t1)`), the program's
        // two conventions (see [`super::Timing`]).
        let reaching = self.timing == super::Timing::WholeSteps;
        let passes = |o: f64| {
            if reaching {
                o > 0.0 && o <= d
            } else {
                o >= 0.0 && o < d
            }
        };
        let mut crossed = false;
        let of = offset(at);
        if passes(of) {
            crossed = true;
            if lane == prev.lane {
                self.crossings.front(det, v, time_at(of))?;
            } else {
                self.tally.lane_changes += 1;
            }
        }
        if let Some(l) = len {
            // The rear is at the detector when the front is `l` past it.
            let or = offset(at + dir * l);
            if or >= 0.0 && or < d && lane == prev.lane {
                self.crossings.rear(det, v, time_at(or));
            }
        }
        Ok(crossed)
    }

    /// The detector of a lane.
    fn lane_detector(&mut self, lane: u32) -> usize {
        let name = self.lane_names[lane as usize].clone();
        self.crossings.detector(&name)
    }

    fn finish(mut self, spec: &Spec, at: f64) -> Result<DataFile, Located> {
        if self.tally.rows == 0 {
            return Err(FormatError::Bad("no rows in it".into()).into());
        }
        if self.place.ring.is_none() && (at < self.lo || at > self.hi) {
            return Err(FormatError::Bad(format!(
                "the detector's position {at} lies outside the positions in it ({} to {})",
                self.lo, self.hi
            ))
            .into());
        }
        let never =
            |f: fn(&Last) -> bool| self.last.iter().filter(|l| !l.crossed && f(l)).count() as u64;
        let upstream_only = never(|l| l.upstream && !l.downstream);
        let downstream_only = never(|l| l.downstream && !l.upstream);
        let all = self.crossings.headways(spec.per_step(), spec.timing);
        let set_aside = BTreeMap::from([
            (reason::DUPLICATE_ROWS, self.tally.duplicates),
            (reason::LANE_CHANGES, self.tally.lane_changes),
            (reason::BACKWARD_MOVES, self.tally.reversals),
            (reason::UPSTREAM_ONLY, upstream_only),
            (reason::DOWNSTREAM_ONLY, downstream_only),
            (reason::NEGATIVE_NET_GAPS, self.crossings.touching),
        ]);
        // Lanes in the order first seen; a lane picked by name is `lane N`.
        let spec = Spec {
            detectors: spec
                .detectors
                .as_ref()
                .map(|ids| ids.iter().map(|i| lane_name(i)).collect()),
            ..spec.clone()
        };
        Ok(DataFile::of_detectors(
            all,
            &spec,
            DataFormat::Trajectories,
            set_aside,
        )?)
    }
}

/// `3` or `lane 3` as the lane's detector name.
fn lane_name(id: &str) -> String {
    if id.starts_with("lane ") {
        id.to_string()
    } else {
        format!("lane {id}")
    }
}
