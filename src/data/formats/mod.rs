//! The files `--data` reads, each into the one [`Sample`]: a list of
//! headways (one per line, or a CSV column, as [`super::parse_headways`]
//! reads them), a SUMO
//! `instantInductionLoop` file ([`sumo`]) and vehicle trajectories with a
//! virtual detector ([`trajectories`]). The format is detected from the
//! content ([`detect`]) unless given.
//!
//! Lists are read whole (64 MiB at most, [`super::MAX_DATA_BYTES`]); loop and
//! trajectory files are streamed (at most [`MAX_STREAM_BYTES`]), keeping
//! per detector only its crossings ([`crossings::MAX_CROSSINGS`] in all)
//! and per vehicle its last sample ([`MAX_VEHICLES`]): memory stays under
//! about 200 MB whatever the file's length.

pub mod crossings;
pub mod stream;
pub mod sumo;
pub mod trajectories;

pub use crossings::{DetectorHeadways, MAX_CROSSINGS, Timing};
pub use trajectories::{Columns, Place};

use super::{DataError, DataUnit, Sample};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// The largest loop or trajectory file read (8 GiB: some 10⁸ rows, a
/// minute's reading).
pub const MAX_STREAM_BYTES: u64 = 8 << 30;

/// The most vehicles whose last sample is kept at once (10⁶, about 100
/// bytes each).
pub const MAX_VEHICLES: usize = 1_000_000;

/// A `--data` file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum DataFormat {
    /// Headways, one number per line (blank and # lines skipped).
    List,
    /// Headways in a named column (`--data-column`) of a CSV with a header.
    Csv,
    /// A SUMO instantInductionLoop output (XML root `instantE1`).
    Sumo,
    /// Vehicle trajectories: a CSV of id, time, position (`--data-columns`).
    Trajectories,
}

/// What the user says about a `--data` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// `None`: detected from the content.
    pub format: Option<DataFormat>,
    /// The headway column of a CSV list.
    pub column: Option<String>,
    /// The loops (SUMO) or lanes (trajectories) to read; `None`: all.
    pub detectors: Option<Vec<String>>,
    /// Trajectories: the columns and their units, and where the detector is.
    pub columns: Option<Columns>,
    pub place: Place,
    /// The unit of the file's times (and, for trajectories, positions:
    /// seconds and metres, or steps and sites).
    pub unit: DataUnit,
    pub dt_s: f64,
    /// How loop and trajectory crossing times become headways.
    pub timing: Timing,
}

impl Spec {
    /// A list of headways of this unit, as `--data` alone reads it.
    pub fn list(unit: DataUnit, dt_s: f64) -> Spec {
        Spec {
            format: None,
            column: None,
            detectors: None,
            columns: None,
            place: Place::default(),
            unit,
            dt_s,
            timing: Timing::WholeSteps,
        }
    }

    /// Seconds (or steps) per step of the file's times.
    fn per_step(&self) -> f64 {
        match self.unit {
            DataUnit::S => self.dt_s,
            DataUnit::Steps => 1.0,
        }
    }
}

/// Why a loop or trajectory file cannot be used; the reader adds the path.
#[derive(Debug, Error, PartialEq)]
pub enum FormatError {
    #[error("{0}")]
    Bad(String),
    #[error("more than {cap} {what} (the most kept in memory): split the file or pick detectors")]
    TooMany { what: &'static str, cap: usize },
    #[error("a trajectory file needs the position of its virtual detector")]
    NoPlace,
}

/// Why records or rows were set aside (or, for net gaps, changed): the
/// keys of [`ReadSummary::set_aside`], each format listing all of its own.
pub mod reason {
    /// SUMO `stay` records: a vehicle standing over the loop, no crossing.
    pub const STAYS: &str = "stays";
    /// SUMO `enter` records repeating one already read.
    pub const DUPLICATE_ENTERS: &str = "duplicate_enters";
    /// SUMO `leave` records with no `enter` of the vehicle before them.
    pub const LEAVES_WITHOUT_ENTER: &str = "leaves_without_enter";
    /// Trajectory rows repeating one already read.
    pub const DUPLICATE_ROWS: &str = "duplicate_rows";
    /// Crossings whose two samples lie in different lanes (a lane change at
    /// the detector): not used.
    pub const LANE_CHANGES: &str = "lane_changes_at_detector";
    /// Moves against the vehicle's direction (not used; on a ring road,
    /// `--data-ring` gives its length).
    pub const BACKWARD_MOVES: &str = "backward_moves";
    /// Vehicles seen upstream of the detector only.
    pub const UPSTREAM_ONLY: &str = "vehicles_upstream_only";
    /// Vehicles seen downstream of the detector only.
    pub const DOWNSTREAM_ONLY: &str = "vehicles_downstream_only";
    /// Net gaps below 0 set to 0 (a front reaching the detector while the
    /// leader's rear is still on it).
    pub const NEGATIVE_NET_GAPS: &str = "negative_net_gaps_set_to_0";
}

/// One loop's or lane's share of a file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectorSummary {
    /// The loop's id, or `lane N`.
    pub name: String,
    pub headways: u64,
    /// In steps (converted with the report's units).
    pub mean_gross_headway: Option<f64>,
    pub net_gaps: u64,
    pub mean_net_gap: Option<f64>,
}

/// What was read from a `--data` file, as the outputs report it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadSummary {
    pub format: DataFormat,
    /// Loops and trajectories: how crossing times became headways.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<Timing>,
    /// Each loop or lane, in the order first seen; the sample pools them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub detectors: Vec<DetectorSummary>,
    /// Records or rows set aside, by reason (every reason listed, 0 too).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub set_aside: BTreeMap<&'static str, u64>,
}

/// A `--data` file read: the pooled sample, each detector's run of it, and
/// the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct DataFile {
    pub sample: Sample,
    /// `sample.headways[segments[i].clone()]` are detector `i`'s, in time
    /// order (one segment for a list).
    pub segments: Vec<std::ops::Range<usize>>,
    pub summary: ReadSummary,
}

impl DataFile {
    /// The sample's segments as slices.
    pub fn segment_slices(&self) -> Vec<&[f64]> {
        self.segments
            .iter()
            .map(|r| &self.sample.headways[r.clone()])
            .collect()
    }

    /// A list's sample, one segment.
    pub(crate) fn of_list(sample: Sample, format: DataFormat) -> DataFile {
        DataFile {
            segments: std::iter::once(0..sample.len()).collect(),
            sample,
            summary: ReadSummary {
                format,
                timing: None,
                detectors: Vec::new(),
                set_aside: BTreeMap::new(),
            },
        }
    }

    /// Detectors' headways pooled, in their order, those not picked by
    /// `spec.detectors` left out (an id picked but absent is an error).
    pub(crate) fn of_detectors(
        all: Vec<DetectorHeadways>,
        spec: &Spec,
        format: DataFormat,
        set_aside: BTreeMap<&'static str, u64>,
    ) -> Result<DataFile, FormatError> {
        let kept: Vec<DetectorHeadways> = match &spec.detectors {
            None => all,
            Some(ids) => {
                let have: Vec<&str> = all.iter().map(|d| d.name.as_str()).collect();
                if let Some(missing) = ids.iter().find(|id| !have.contains(&id.as_str())) {
                    return Err(FormatError::Bad(format!(
                        "no detector {missing:?} in it (it has {})",
                        shown_list(&have)
                    )));
                }
                all.into_iter().filter(|d| ids.contains(&d.name)).collect()
            }
        };
        let mut headways = Vec::new();
        let mut segments = Vec::new();
        let mut detectors = Vec::new();
        for d in kept {
            let start = headways.len();
            headways.extend_from_slice(&d.gross);
            segments.push(start..headways.len());
            let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
            detectors.push(DetectorSummary {
                mean_gross_headway: mean(&d.gross),
                mean_net_gap: mean(&d.net),
                headways: d.gross.len() as u64,
                net_gaps: d.net.len() as u64,
                name: d.name,
            });
        }
        if headways.is_empty() {
            return Err(FormatError::Bad(
                "no headways in it (no detector saw two vehicles)".into(),
            ));
        }
        Ok(DataFile {
            sample: Sample { headways },
            segments,
            summary: ReadSummary {
                format,
                timing: Some(spec.timing),
                detectors,
                set_aside,
            },
        })
    }
}

/// At most 8 names of a list, quoted, for a message.
fn shown_list(names: &[&str]) -> String {
    let mut s: Vec<String> = names.iter().take(8).map(|n| format!("{n:?}")).collect();
    if names.len() > 8 {
        s.push(format!("… {} in all", names.len()));
    }
    if s.is_empty() {
        "none".into()
    } else {
        s.join(", ")
    }
}

/// The format of a file from its first bytes: XML with an `instantE1` root
/// is SUMO's loop output (other XML is refused by [`sumo`] with what it
/// is); a CSV header naming an id, a time and a position column is a
/// trajectory file; a header naming the `--data-column` is a CSV list;
/// anything else a list.
pub fn detect(head: &[u8], spec: &Spec) -> DataFormat {
    let text = String::from_utf8_lossy(head);
    let text = text.trim_start_matches('\u{feff}').trim_start();
    if text.starts_with('<') {
        return DataFormat::Sumo;
    }
    if spec.columns.is_some() || spec.place.at.is_some() {
        return DataFormat::Trajectories;
    }
    if spec.column.is_some() {
        return DataFormat::Csv;
    }
    let header = text
        .lines()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .unwrap_or("");
    if trajectories::looks_like_header(header) {
        DataFormat::Trajectories
    } else {
        DataFormat::List
    }
}

/// Reads `path` (`-`: standard input) as `spec` says.
pub fn read(path: &Path, spec: &Spec) -> Result<DataFile, DataError> {
    read_with(path, spec, &stream::Limits::default())
}

/// [`read`] under `limits` (the tests' small ones).
pub(crate) fn read_with(
    path: &Path,
    spec: &Spec,
    limits: &stream::Limits,
) -> Result<DataFile, DataError> {
    let name = path.display().to_string();
    let mut input = stream::Input::open(path, limits)?;
    let format = match spec.format {
        Some(f) => f,
        None => detect(input.head(), spec),
    };
    let wrap = |e: FormatError| DataError::Format {
        path: name.clone(),
        what: e.to_string(),
    };
    match format {
        DataFormat::List | DataFormat::Csv => {
            let bytes = input.whole(super::MAX_DATA_BYTES)?;
            let column = match format {
                DataFormat::Csv => Some(spec.column.as_deref().ok_or_else(|| {
                    wrap(FormatError::Bad(
                        "a CSV list needs the name of its headway column".into(),
                    ))
                })?),
                _ => spec.column.as_deref(),
            };
            let values = super::parse_headways(&bytes, &name, column)?;
            let sample = Sample::from_values(values, spec.unit, spec.dt_s);
            // A gross headway, front to front, is never 0: a list of
            // nothing else is not headways.
            sample.check_positive(&name)?;
            Ok(DataFile::of_list(sample, format))
        }
        DataFormat::Sumo => sumo::read(&mut input, spec, limits).map_err(|e| input.located(e)),
        DataFormat::Trajectories => {
            trajectories::read(&mut input, spec, limits).map_err(|e| input.located(e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::stream::Limits;
    use super::*;

    fn spec() -> Spec {
        Spec::list(DataUnit::S, 1.0)
    }

    fn file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d");
        std::fs::write(&p, text).unwrap();
        (dir, p)
    }

    fn read_text(text: &str, spec: &Spec) -> Result<DataFile, String> {
        let (_d, p) = file(text);
        read(&p, spec).map_err(|e| e.to_string())
    }

    const LOOPS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- a comment -->
<instantE1 xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
    <instantOut id="a" time="10.00" state="enter" vehID="v1" speed="7.50" length="7.50" type="ca"/>
    <instantOut id="b" time="10.40" state="enter" vehID="v9" speed="7.50" length="7.50" type="ca"/>
    <instantOut id="a" time="10.00" state="stay" vehID="v1" speed="7.50" length="7.50" type="ca"/>
    <instantOut id="a" time="11.00" state="leave" vehID="v1" speed="7.50" length="7.50" type="ca"/>
    <instantOut id="a" time="12.67" state="enter" vehID="v2" speed="22.50" length="7.50" type="ca"/>
    <instantOut id="a" time="12.67" state="enter" vehID="v2" speed="22.50" length="7.50" type="ca"/>
    <instantOut id="a" time="14.20" state="enter" vehID="v3" speed="7.50" length="7.50" type="ca"/>
    <instantOut id="a" time="13.00" state="leave" vehID="v2" speed="7.50" length="7.50" type="ca"/>
    <instantOut id="b" time="12.00" state="enter" vehID="v8" speed="7.50" length="7.50" type="ca"/>
</instantE1>
"#;

    #[test]
    fn sumo_loops_are_detected_split_by_loop_and_put_on_both_conventions() {
        let f = read_text(LOOPS, &spec()).unwrap();
        assert_eq!(f.summary.format, DataFormat::Sumo);
        // Loop a: fronts at 10, 12.67, 14.2 → steps 10, 13, 15; loop b:
        // 10.4, 12 → 11, 12.
        assert_eq!(f.sample.headways, vec![3.0, 2.0, 1.0]);
        assert_eq!(f.segments, vec![0..2, 2..3]);
        let names: Vec<&str> = f
            .summary
            .detectors
            .iter()
            .map(|d| d.name.as_str())
            .collect();
        assert_eq!(names, ["a", "b"]);
        let a = &f.summary.detectors[0];
        // Net gaps: 12.67 − 11 and 14.2 − 13.
        assert!(
            (a.mean_net_gap.unwrap() - (1.67 + 1.2) / 2.0).abs() < 1e-9,
            "{a:?}"
        );
        assert_eq!(f.summary.set_aside[reason::DUPLICATE_ENTERS], 1);
        assert_eq!(f.summary.set_aside[reason::STAYS], 1);
        let interp = Spec {
            timing: Timing::Interpolated,
            dt_s: 0.5,
            ..spec()
        };
        // Interpolated: between leave records (the front leaving a point a
        // length downstream), v1 at 11 and v2 at 13; loop b has none.
        let f = read_text(LOOPS, &interp).unwrap();
        assert_eq!(f.sample.headways, vec![4.0]);
        assert_eq!(f.summary.detectors[1].headways, 0);
        // One loop picked; one absent named with those there.
        let pick = Spec {
            detectors: Some(vec!["b".into()]),
            ..spec()
        };
        assert_eq!(read_text(LOOPS, &pick).unwrap().sample.headways, vec![1.0]);
        let none = Spec {
            detectors: Some(vec!["zz".into()]),
            ..spec()
        };
        let e = read_text(LOOPS, &none).unwrap_err();
        assert!(
            e.contains("no loop \"zz\" in it (it has \"a\", \"b\")"),
            "{e}"
        );
    }

    #[test]
    fn broken_and_hostile_xml_is_one_line_naming_the_place() {
        let cut = &LOOPS[..LOOPS.len() - 60];
        let e = read_text(cut, &spec()).unwrap_err();
        assert!(
            e.contains("truncated") || e.contains("not well-formed"),
            "{e}"
        );
        assert!(e.contains(", line "), "{e}");
        let bomb = r#"<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">]>
<instantE1><instantOut id="&lol2;" time="1" state="enter" vehID="v" speed="1" length="1"/></instantE1>"#;
        let e = read_text(bomb, &spec()).unwrap_err();
        assert!(
            e.contains("document type declaration") && e.contains("line 2"),
            "{e}"
        );
        let entity =
            r#"<instantE1><instantOut id="&lol;" time="1" state="enter" vehID="v"/></instantE1>"#;
        let e = read_text(entity, &spec()).unwrap_err();
        assert!(e.contains("cannot be read"), "{e}");
        let e1 = r#"<?xml version="1.0"?><detector><interval begin="0" end="60" id="d" nVehContrib="3" flow="180"/></detector>"#;
        let e = read_text(e1, &spec()).unwrap_err();
        assert!(
            e.contains("aggregated per interval") && e.contains("no headways"),
            "{e}"
        );
        let other = "<fcd-export><timestep time=\"1\"/></fcd-export>";
        assert!(
            read_text(other, &spec())
                .unwrap_err()
                .contains("root element <fcd-export>")
        );
        let bad_time =
            r#"<instantE1><instantOut id="a" time="-1" state="enter" vehID="v"/></instantE1>"#;
        assert!(
            read_text(bad_time, &spec())
                .unwrap_err()
                .contains("time \"-1\"")
        );
        let no_state = r#"<instantE1><instantOut id="a" time="1" vehID="v"/></instantE1>"#;
        assert!(
            read_text(no_state, &spec())
                .unwrap_err()
                .contains("\"state\" attribute")
        );
        for e in [
            read_text(
                "",
                &Spec {
                    format: Some(DataFormat::Sumo),
                    ..spec()
                },
            )
            .unwrap_err(),
            read_text("<instantE1/>", &spec()).unwrap_err(),
        ] {
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn caps_are_errors_before_memory_runs_out() {
        let (_d, p) = file(LOOPS);
        let small = |bytes, crossings, vehicles| Limits {
            bytes,
            crossings,
            vehicles,
        };
        let e = read_with(&p, &spec(), &small(100, 10, 10))
            .unwrap_err()
            .to_string();
        assert!(e.contains("larger than 100 bytes"), "{e}");
        let e = read_with(&p, &spec(), &small(1 << 20, 2, 10))
            .unwrap_err()
            .to_string();
        assert!(e.contains("more than 2 crossings"), "{e}");
        let e = read_with(&p, &spec(), &small(1 << 20, 10, 2))
            .unwrap_err()
            .to_string();
        assert!(e.contains("more than 2 vehicles"), "{e}");
    }

    fn traj(at: f64) -> Spec {
        Spec {
            place: Place {
                at: Some(at),
                ring: None,
            },
            ..spec()
        }
    }

    #[test]
    fn trajectories_cross_a_virtual_detector_per_lane_by_interpolation() {
        // Two lanes; v3 changes lane across x = 10; v4 never reaches it,
        // v5 starts past it; a duplicate row.
        let text = "id,time,x,lane,length\n\
            v1,0,0,1,4\nv1,1,8,1,4\nv1,2,16,1,4\n\
            v2,1,2,1,4\nv2,2,12,1,4\nv2,2,12,1,4\nv2,3,20,1,4\n\
            v3,0,5,1,4\nv3,1,15,2,4\n\
            v4,0,1,2,4\nv4,5,3,2,4\n\
            v5,0,11,2,4\nv5,1,30,2,4\n\
            v6,0,0,2,4\nv6,2,20,2,4\n";
        let f = read_text(text, &traj(10.0)).unwrap();
        assert_eq!(f.summary.format, DataFormat::Trajectories);
        let s = &f.summary.set_aside;
        assert_eq!(s[reason::DUPLICATE_ROWS], 1);
        assert_eq!(s[reason::LANE_CHANGES], 1);
        assert_eq!(s[reason::UPSTREAM_ONLY], 1);
        assert_eq!(s[reason::DOWNSTREAM_ONLY], 1);
        // Lane 1: v1 at 1.25, v2 at 1.8 → steps 2, 2.
        let lane1 = &f.summary.detectors[0];
        assert_eq!((lane1.name.as_str(), lane1.headways), ("lane 1", 1));
        assert_eq!(f.sample.headways, vec![0.0]);
        let interp = Spec {
            timing: Timing::Interpolated,
            ..traj(10.0)
        };
        let f = read_text(text, &interp).unwrap();
        assert_eq!(f.sample.headways, vec![0.55]);
        // v1's rear (front at 14) at 1.75, v2's front at 1.8: net 0.05.
        assert!((f.summary.detectors[0].mean_net_gap.unwrap() - 0.05).abs() < 1e-9);
    }

    #[test]
    fn presets_convert_their_units_and_the_low_edge() {
        // NGSIM: ms and feet (10 ft = 3.048 m); detector at 3.048 m.
        let ngsim = "Vehicle_ID,Frame_ID,Global_Time,Local_Y,Lane_ID,v_Length\n\
            1,1,1000,0,1,15\n1,2,2000,20,1,15\n2,1,1500,0,1,15\n2,2,2500,20,1,15\n";
        let f = read_text(ngsim, &traj(3.048)).unwrap();
        assert_eq!(f.summary.detectors[0].name, "lane 1");
        let interp = Spec {
            timing: Timing::Interpolated,
            ..traj(3.048)
        };
        assert_eq!(
            read_text(ngsim, &interp).unwrap().sample.headways,
            vec![0.5]
        );
        // highD: frames at 25 fps, x the box's low edge: moving +x the front
        // is x + width, moving −x it is x.
        let highd = "id,frame,x,y,width,height,laneId\n\
            1,0,0,1,5,2,2\n1,25,10,1,5,2,2\n2,25,0,1,5,2,2\n2,50,10,1,5,2,2\n\
            3,0,20,9,5,2,5\n3,25,10,9,5,2,5\n4,50,20,9,5,2,5\n4,75,10,9,5,2,5\n";
        let f = read_text(
            highd,
            &Spec {
                timing: Timing::Interpolated,
                ..traj(12.0)
            },
        )
        .unwrap();
        // Lane 2 (+x): fronts at x + 5 = 12 at 0.7 s and 1.7 s; lane 5
        // (−x): fronts at 12 at 0.8 s and 2.8 s.
        assert_eq!(f.sample.headways, vec![1.0, 2.0]);
        let cols = Columns::parse("id=car,t=sec,x=pos", None).unwrap();
        assert_eq!((cols.id.as_str(), cols.lane.clone()), ("car", None));
        assert!(
            Columns::parse("id=a,t=b", None)
                .unwrap_err()
                .contains("all needed")
        );
        assert!(
            Columns::parse("id=a,t=b,x=c,speed=d", None)
                .unwrap_err()
                .contains("\"speed\"")
        );
        assert_eq!(
            Columns::parse("highd", Some(50.0)).unwrap().time_scale,
            0.02
        );
    }

    #[test]
    fn bad_trajectories_are_one_line_naming_the_line() {
        let back = "id,time,x\na,0,0\na,2,5\na,1,9\n";
        let e = read_text(back, &traj(3.0)).unwrap_err();
        assert!(e.contains("line 4") && e.contains("time order"), "{e}");
        let clash = "id,time,x\na,0,0\na,0,5\n";
        assert!(
            read_text(clash, &traj(3.0))
                .unwrap_err()
                .contains("two rows at time 0")
        );
        let missing = "id,time,x\na,0,0\n";
        let cols = Spec {
            columns: Some(Columns::parse("id=id,t=time,x=x,lane=lane", None).unwrap()),
            ..traj(3.0)
        };
        let e = read_text(missing, &cols).unwrap_err();
        assert!(
            e.contains("no column named \"lane\"") && e.contains("line 1"),
            "{e}"
        );
        let e = read_text("id,time,x\na,0,0\na,1,5\n", &traj(50.0)).unwrap_err();
        assert!(e.contains("outside the positions in it (0 to 5)"), "{e}");
        let e = read_text("id,time,x\na,0,0\na,1,5\n", &spec()).unwrap_err();
        assert!(
            e.contains("needs the position of its virtual detector"),
            "{e}"
        );
        let e = read_text("id,time,x\na,0,zz\n", &traj(1.0)).unwrap_err();
        assert!(e.contains("line 2") && e.contains("position \"zz\""), "{e}");
        let e = read_text("id,time,x\na,0,0\nb,0,9\n", &traj(5.0)).unwrap_err();
        assert!(e.contains("no headways"), "{e}");
    }

    #[test]
    fn a_ring_wraps_and_without_its_length_the_wrap_is_a_reversal() {
        // A ring of 100: the detector at 2, vehicles passing 98 → 4.
        let text = "id,time,x\na,0,96\na,1,4\nb,1,96\nb,2,6\nc,2,94\nc,3,3\n";
        let ring = Spec {
            place: Place {
                at: Some(2.0),
                ring: Some(100.0),
            },
            timing: Timing::Interpolated,
            ..spec()
        };
        let f = read_text(text, &ring).unwrap();
        // a at 0.75, b at 1.6, c at 2 + 8/9.
        let h = &f.sample.headways;
        assert!(
            h.len() == 2 && h[0] == 0.85 && (h[1] - (0.4 + 8.0 / 9.0)).abs() < 1e-9,
            "{h:?}"
        );
        // Without the ring's length the positions seem to end before 2.
        let e = read_text(text, &traj(2.0)).unwrap_err();
        assert!(e.contains("outside the positions in it (3 to 96)"), "{e}");
    }

    #[test]
    fn lists_read_as_before() {
        let f = read_text("1.5\n# x\n2\n", &spec()).unwrap();
        assert_eq!(
            (f.summary.format, f.sample.headways.clone()),
            (DataFormat::List, vec![1.5, 2.0])
        );
        let csv = Spec {
            column: Some("h".into()),
            ..spec()
        };
        let f = read_text("t,h\n0,3\n", &csv).unwrap();
        assert_eq!(
            (f.summary.format, f.sample.headways),
            (DataFormat::Csv, vec![3.0])
        );
        let e = read_text("1\n-2\n", &spec()).unwrap_err();
        assert!(
            e.ends_with("line 2: \"-2\" is negative (a headway must be a finite number >= 0)"),
            "{e}"
        );
        let forced = Spec {
            format: Some(DataFormat::Csv),
            ..spec()
        };
        assert!(
            !read_text("h\n1\n", &forced)
                .unwrap_err()
                .contains("--data-column")
        );
    }
}
