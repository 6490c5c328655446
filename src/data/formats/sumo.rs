//! SUMO's `instantInductionLoop` output: one `instantOut` record per
//! vehicle entering (front reaching the loop) or leaving (rear passing it),
//! in an XML file with root `instantE1`.
//!
//! SUMO interpolates these times inside its step: a vehicle is taken to move
//! at the step's speed through it (its Euler update), so a front that
//! reaches the loop a third of the way through the step from `T − 1` to `T`
//! is recorded at `T − 2/3`.
//!
//! The two conventions of the program, on a SUMO ring configured as the CA
//! (loops on cell boundaries), are met exactly:
//!
//! - [`Timing::WholeSteps`]: the step in which the front reached the loop,
//!   `⌈enter⌉`, the step headways of the bond behind it;
//! - [`Timing::Interpolated`]: the program's front passes a point when it
//!   *leaves* it (in `[t − 1, t)`), SUMO's front when it *reaches* it (in
//!   `(T − 1, T]`); the two differ for a vehicle that stops with its front
//!   on the loop, which on the cell grid is common. SUMO's `leave` record,
//!   the rear leaving the loop, is the front leaving a point one vehicle
//!   length downstream: the gross headways are those between successive
//!   `leave` records. (Between `enter` records, 90 662 headways of a Vmax 5
//!   ring give 2 471 for the squared z-scores of 60 bins against the
//!   model, between `leave` records 162; see `docs/guide.md`.)
//!
//! Net gaps are the time from the leader's `leave` to the follower's
//! `enter`, as measured.
//!
//! Streamed with `quick-xml`, which expands no entity: a document type
//! declaration (the vehicle of entity-expansion bombs; SUMO writes none) is
//! refused, and so is any reference to an undeclared entity.

use super::crossings::Crossings;
use super::stream::{Input, Limits, Located};
use super::{DataFile, DataFormat, FormatError, Spec, Timing, reason};
use quick_xml::events::{BytesStart, Event};
use std::collections::{BTreeMap, HashMap, HashSet};

/// One record's fields.
struct Record<'a> {
    id: std::borrow::Cow<'a, str>,
    time: f64,
    state: State,
    vehicle: std::borrow::Cow<'a, str>,
}

#[derive(Clone, Copy, PartialEq)]
enum State {
    Enter,
    Leave,
    Stay,
}

/// The SUMO E1 (aggregated inductionLoop) output, which cannot be used.
const E1_NOTE: &str = "a SUMO inductionLoop (E1) output aggregated per interval: it counts vehicles (nVehContrib, flow, occupancy, speed) but times none, so it has no headways; give an instantInductionLoop's output instead";

/// Reads the loops of a SUMO `instantE1` file.
pub fn read(input: &mut Input, spec: &Spec, limits: &Limits) -> Result<DataFile, Located> {
    let mut loops = Loops::new(limits);
    let mut depth = 0usize;
    let mut root_seen = false;
    let mut buf = Vec::new();
    let mut reader = quick_xml::Reader::from_reader(Bounded {
        input: &mut *input,
        used: 0,
        too_long: false,
    });
    loop {
        reader.get_mut().used = 0;
        let event = reader.read_event_into(&mut buf).map_err(|e| {
            if reader.get_ref().too_long {
                Located::At(format!(
                    "an element longer than {MAX_ELEMENT} bytes: not a SUMO record"
                ))
            } else {
                xml_error(e)
            }
        })?;
        let (start, empty) = match &event {
            Event::Start(e) => (Some(e), false),
            Event::Empty(e) => (Some(e), true),
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                (None, false)
            }
            Event::DocType(_) => {
                return Err(Located::At(
                    "a document type declaration (<!DOCTYPE …>): SUMO writes none, and its entities are not expanded".into(),
                ));
            }
            Event::Eof if depth > 0 || !root_seen => {
                return Err(Located::At(if root_seen {
                    "the file ends inside an element: truncated?".into()
                } else {
                    "no XML element in it".into()
                }));
            }
            Event::Eof => break,
            Event::GeneralRef(_) => {
                return Err(Located::At("an entity reference outside any value".into()));
            }
            _ => (None, false),
        };
        if let Some(e) = start {
            let name = e.local_name();
            if depth == 0 {
                check_root(name.as_ref(), root_seen)?;
                root_seen = true;
            } else if depth == 1 && name.as_ref() == "instantOut" {
                loops.add(record(e)?, spec)?;
            }
            if !empty {
                depth += 1;
            }
        }
        buf.clear();
    }
    loops.finish(spec)
}

/// The longest element (or text between two) read: a SUMO record is a line
/// of a hundred bytes, and quick-xml holds a whole element in memory.
pub const MAX_ELEMENT: usize = 1 << 20;

/// The file as quick-xml reads it: an error, not an allocation, once one
/// event has taken more than [`MAX_ELEMENT`] bytes (`used` is reset before
/// each).
struct Bounded<'a> {
    input: &'a mut Input,
    used: usize,
    too_long: bool,
}

impl std::io::Read for Bounded<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        crate::io::read::read_through_buffer(self, out)
    }
}

impl std::io::BufRead for Bounded<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        if self.used > MAX_ELEMENT {
            self.too_long = true;
            return Err(std::io::Error::other("an element over its cap"));
        }
        self.input.fill_buf()
    }

    fn consume(&mut self, amt: usize) {
        self.used += amt;
        self.input.consume(amt);
    }
}

/// The loops' crossings while the file is read.
struct Loops {
    crossings: Crossings,
    /// The leave records as crossings of their own: the gross headways of
    /// the interpolated convention.
    leaves: Crossings,
    vehicles: HashMap<String, u32>,
    max_vehicles: usize,
    loops: HashMap<String, usize>,
    /// Every loop id in the file, picked or not.
    seen: HashSet<String>,
    stays: u64,
    duplicates: u64,
    last_front: HashMap<(usize, u32), f64>,
}

impl Loops {
    fn new(limits: &Limits) -> Loops {
        Loops {
            crossings: Crossings::new(limits.crossings),
            leaves: Crossings::new(limits.crossings),
            vehicles: HashMap::new(),
            max_vehicles: limits.vehicles,
            loops: HashMap::new(),
            seen: HashSet::new(),
            stays: 0,
            duplicates: 0,
            last_front: HashMap::new(),
        }
    }

    /// One `instantOut` record.
    fn add(&mut self, r: Record<'_>, spec: &Spec) -> Result<(), Located> {
        if !self.seen.contains(r.id.as_ref()) {
            self.seen.insert(r.id.to_string());
        }
        let picked = spec
            .detectors
            .as_ref()
            .is_none_or(|ids| ids.iter().any(|i| *i == r.id));
        if !picked {
            return Ok(());
        }
        let next = self.vehicles.len() as u32;
        if self.vehicles.len() >= self.max_vehicles
            && !self.vehicles.contains_key(r.vehicle.as_ref())
        {
            return Err(FormatError::TooMany {
                what: "vehicles",
                cap: self.max_vehicles,
            }
            .into());
        }
        let v = *self.vehicles.entry(r.vehicle.to_string()).or_insert(next);
        let d = match self.loops.get(r.id.as_ref()) {
            Some(&d) => d,
            None => {
                let d = self.crossings.detector(&r.id);
                self.loops.insert(r.id.to_string(), d);
                d
            }
        };
        match r.state {
            State::Enter if self.last_front.get(&(d, v)) == Some(&r.time) => self.duplicates += 1,
            State::Enter => {
                self.last_front.insert((d, v), r.time);
                self.crossings.front(d, v, r.time)?;
            }
            State::Leave => {
                self.crossings.rear(d, v, r.time);
                if spec.timing == Timing::Interpolated {
                    let l = self.leaves.detector(&r.id);
                    self.leaves.front(l, v, r.time)?;
                }
            }
            State::Stay => self.stays += 1,
        }
        Ok(())
    }

    /// The loops' headways, the picked loops checked against those seen.
    fn finish(mut self, spec: &Spec) -> Result<DataFile, Located> {
        if let Some(ids) = &spec.detectors
            && let Some(missing) = ids.iter().find(|i| !self.seen.contains(*i))
        {
            let mut have: Vec<&str> = self.seen.iter().map(|s| s.as_str()).collect();
            have.sort_unstable();
            return Err(FormatError::Bad(format!(
                "no loop {missing:?} in it (it has {})",
                super::shown_list(&have)
            ))
            .into());
        }
        let mut all = self.crossings.headways(spec.per_step(), spec.timing);
        if spec.timing == Timing::Interpolated {
            let by_leave = self.leaves.headways(spec.per_step(), spec.timing);
            for d in &mut all {
                let l = by_leave.iter().find(|l| l.name == d.name);
                d.times = l.map_or_else(Vec::new, |l| l.times.clone());
                d.gross = l.map_or_else(Vec::new, |l| l.gross.clone());
            }
        }
        let set_aside = BTreeMap::from([
            (reason::STAYS, self.stays),
            (reason::DUPLICATE_ENTERS, self.duplicates),
            (
                reason::LEAVES_WITHOUT_ENTER,
                self.crossings.rears_without_front,
            ),
            (reason::NEGATIVE_NET_GAPS, self.crossings.touching),
        ]);
        let all_picked = Spec {
            detectors: None,
            ..spec.clone()
        };
        Ok(DataFile::of_detectors(
            all,
            &all_picked,
            DataFormat::Sumo,
            set_aside,
        )?)
    }
}

/// The root must be `instantE1`; an E1 file and other XML are refused
/// saying what they are.
fn check_root(name: &str, root_seen: bool) -> Result<(), Located> {
    if root_seen {
        return Err(Located::At("a second root element".into()));
    }
    match name {
        "instantE1" => Ok(()),
        "detector" => Err(Located::File(FormatError::Bad(E1_NOTE.into()))),
        other => Err(Located::At(format!(
            "root element <{}>, not SUMO's <instantE1> (an instantInductionLoop's output)",
            shown(other)
        ))),
    }
}

/// The fields of one `instantOut`.
fn record<'a>(e: &'a BytesStart<'a>) -> Result<Record<'a>, Located> {
    let (mut id, mut time, mut state, mut vehicle) = (None, None, None, None);
    for a in e.attributes() {
        let a = a.map_err(|err| Located::At(format!("an unreadable attribute: {err}")))?;
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|err| Located::At(format!("an attribute value that cannot be read: {err}")))?;
        match a.key.as_ref() {
            "id" => id = Some(value),
            "time" => time = Some(value),
            "state" => state = Some(value),
            "vehID" => vehicle = Some(value),
            _ => {}
        }
    }
    let missing =
        |what: &str| Located::At(format!("an <instantOut> without its {what:?} attribute"));
    let time_text = time.ok_or_else(|| missing("time"))?;
    let time = match time_text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => t + 0.0,
        _ => {
            return Err(Located::At(format!(
                "time {:?} is not a finite number >= 0",
                shown(&time_text)
            )));
        }
    };
    let state = match state.ok_or_else(|| missing("state"))?.as_ref() {
        "enter" => State::Enter,
        "leave" => State::Leave,
        "stay" => State::Stay,
        other => {
            return Err(Located::At(format!(
                "state {:?}: not enter, leave or stay",
                shown(other)
            )));
        }
    };
    Ok(Record {
        id: id.ok_or_else(|| missing("id"))?,
        time,
        state,
        vehicle: vehicle.ok_or_else(|| missing("vehID"))?,
    })
}

/// At most 40 characters of a value, for a message.
fn shown(s: &str) -> String {
    s.chars().take(40).collect()
}

fn xml_error(e: quick_xml::Error) -> Located {
    match e {
        quick_xml::Error::Io(io) => Located::Io(
            std::sync::Arc::try_unwrap(io)
                .unwrap_or_else(|a| std::io::Error::new(a.kind(), a.to_string())),
        ),
        other => Located::At(format!("not well-formed XML: {other}")),
    }
}
