//! `ns-tui merge`: shards back into the output of the whole run.
//!
//! Three kinds of file are merged, each into what the unsharded command
//! writes, byte for byte: the JSON of `headway --shard K/N` (replicas; of
//! one detector or of a list, a report per site), and
//! the files of `sweep --shard K/N` and `figures --shard K/N` ((point,
//! replica) jobs). Nothing in a file is trusted: it is read with a size cap,
//! its `params` go through the command's own validation (the same functions
//! as the command line), and every replica's statistics are checked against
//! them ([`super::shard::check_replica`]). The files must be all N shards of
//! one run, each once; missing or repeated ones are named by their K.
//! Shards are in lattice units; `--units si` converts the merged output
//! exactly as the unsharded command converts its own.

use super::options::{units_of, write_out};
use super::shard::{
    self, Kind, MAX_SHARD_BYTES, PARSED_PER_TEXT_BYTE, Read, bad, cut, parse, same_as_written,
    same_run,
};
use crate::cli::{DataArgs, EndsArgs, HeadwayArgs, MergeArgs, OutputArgs, RoadArgs};
use crate::input::{BadInput, printable};
use ns_tui::io::read::read_bounded;
use ns_tui::measure::{Crossing, DetectorMode, Pool, ReplicaStats};
use ns_tui::params::{BoundaryKind, Shard};
use ns_tui::report::{
    Document, FIGURES_SHARD, FORMAT_VERSION, Format, Head, HeadwayFile, ReportParamsWire,
    SWEEP_SHARD, SitesFile,
};
use ns_tui::units::Units;

fn recognise(name: String, text: Vec<u8>) -> Result<Read, BadInput> {
    let head: Head = serde_json::from_slice(&text).map_err(|e| {
        bad(
            &name,
            format_args!("not the JSON of an ns-tui run or shard ({e})"),
        )
    })?;
    let kind = match head.kind.as_deref() {
        None if head.params.is_none() && head.detectors.is_some() => Kind::Sites,
        None => Kind::Headway,
        Some(SWEEP_SHARD) => Kind::Sweep,
        Some(FIGURES_SHARD) => Kind::Figures,
        Some(other) => {
            return Err(bad(
                &name,
                format_args!(
                    "kind '{}' is not one merge reads ('{SWEEP_SHARD}', '{FIGURES_SHARD}', or a headway report)",
                    cut(other)
                ),
            ));
        }
    };
    // A list's version is in its sites' params (the first one's here; each
    // site's params are checked against the others' when merged).
    let params = match head.detectors {
        Some(sites) if kind == Kind::Sites => sites.into_iter().next().and_then(|s| s.params),
        _ => head.params,
    };
    let version = params.and_then(|p| p.version);
    match version {
        Some(v) if v.as_u64() == Some(FORMAT_VERSION) => Ok(Read { name, kind, text }),
        Some(v) => Err(bad(
            &name,
            format_args!(
                "params.version {} is not {FORMAT_VERSION}, the only format this ns-tui reads (merge with the ns-tui that wrote it)",
                cut(&v.to_string())
            ),
        )),
        None => Err(bad(
            &name,
            "no params.version: not the JSON of an ns-tui run or shard (or written before shards had a version: rerun it)",
        )),
    }
}

/// `ns-tui merge`: the union of the shards, reported exactly as the
/// unsharded run reports it. Refusals are bad input (exit 2).
pub fn merge(args: &MergeArgs) -> anyhow::Result<()> {
    // Units are an output choice, made here: every shard is in lattice
    // units (its command refuses --units si with --shard), so the merged
    // statistics are exact and converted once, as the unsharded run's are.
    let (units, _) = units_of(&args.units)?;
    let mut reads = Vec::new();
    let mut parsed = 0u64;
    for path in &args.files {
        let name = match path.to_str() {
            Some("-") => "standard input".to_string(),
            _ => path.display().to_string(),
        };
        let text = read_bounded(path, MAX_SHARD_BYTES, "shard file")
            .map_err(|e| BadInput::new(printable(&e.to_string())))?;
        // Everything parsed stays until the end: count it before parsing.
        parsed = parsed.saturating_add(text.len() as u64 * PARSED_PER_TEXT_BYTE);
        super::memory::check_bytes(parsed, &format!("merging the files up to {name}"), "")?;
        reads.push(recognise(name, text)?);
    }
    let first = reads.first().expect("clap requires at least one file");
    if let Some(other) = reads.iter().find(|r| r.kind != first.kind) {
        return Err(bad(
            &other.name,
            format_args!(
                "is {}, but {} is {}",
                other.kind.name(),
                first.name,
                first.kind.name()
            ),
        )
        .into());
    }
    let output = args.output.as_deref();
    match first.kind {
        Kind::Headway => merge_headway(&reads, args, units),
        Kind::Sites => merge_sites(&reads, args, units),
        Kind::Sweep => super::sweep::merge_shards(&reads, output, args.format, units),
        Kind::Figures if args.format.is_some() => Err(BadInput::new(
            "--format applies to merging headway and sweep shards: the figures are written as CSV and SVG",
        )
        .into()),
        Kind::Figures => super::figures::merge_shards(&reads, output, units),
    }
}

/// The options a headway report's params stand for: what `merge` sends
/// through `headway`'s own validation.
fn headway_args(w: &ReportParamsWire) -> HeadwayArgs {
    HeadwayArgs {
        sim: super::shard::sim_args_of!(w, density: w.density),
        road: RoadArgs {
            boundary: w.boundary.unwrap_or(BoundaryKind::Ring),
            ends: EndsArgs {
                alpha: w.alpha,
                beta: w.beta,
            },
            defect: w.defect.clone(),
        },
        steps: w.steps,
        detector: w.detector.clone(),
        tmax: w.tmax,
        bin: w.bin,
        crossing: w.crossing.unwrap_or(Crossing::Step),
        // A shard carries no data file.
        data: DataArgs::default(),
        replicas: Some(w.replicas),
        shard: w.shard.clone(),
        // The replicas carry their dependence, if they recorded it.
        dependence: false,
        out: OutputArgs::of_shard(Format::Json),
    }
}

/// Refuses the replicas `data` of a file at detector `mode` unless they
/// are exactly its shard's, each one a run of the plan can write.
fn check_replicas(
    name: &str,
    plan: &super::headway::Plan,
    mode: DetectorMode,
    data: &[ReplicaStats],
) -> Result<(), BadInput> {
    let p = &plan.params;
    let ks: Vec<u64> = data.iter().map(|s| s.replica).collect();
    shard::check_jobs(&ks, p.replicas, p.shard, "replica").map_err(|m| bad(name, m))?;
    let expect = shard::Expect {
        sim: &p.sim,
        warmup: p.warmup,
        steps: p.steps,
        mode,
        bins: plan.bins,
    };
    for s in data {
        shard::check_replica(&expect, s).map_err(|m| {
            bad(
                name,
                format_args!("replica {} is inconsistent: {m}", s.replica),
            )
        })?;
    }
    Ok(())
}

/// `merge` of headway reports: written in `--format` (JSON by default, as
/// the shards are) and `--units`, as `headway` writes the unsharded run.
fn merge_headway(reads: &[Read], args: &MergeArgs, units: Units) -> anyhow::Result<()> {
    let format = args.format.unwrap_or(Format::Json);
    // One point: the run's replicas.
    let mut shards = shard::PointShards::new();
    for r in reads {
        let file: HeadwayFile = parse(r)?;
        let plan = super::headway::plan(&headway_args(&file.params))
            .map_err(|e| bad(&r.name, format_args!("params are not a valid run: {e}")))?;
        same_as_written(&r.name, &file.params, &plan.params.wire())?;
        let p = &plan.params;
        let shard = p.shard.unwrap_or(Shard { k: 0, n: 1 });
        let mut whole = plan.params.clone();
        whole.shard = None;
        let run = super::headway::Plan {
            params: whole,
            bins: plan.bins,
            format,
            sites: None,
        };
        // The same run as the first file's before its replicas are checked.
        shards.same_as_first(&run, |f0, p0, run| {
            same_run(&r.name, f0, &p0.params, &run.params)
        })?;
        check_replicas(&r.name, &plan, p.detector, &file.replica_data)?;
        shards.add(&r.name, run, shard, [file.replica_data]);
    }
    let (_, plan, mut points) = shards.finish()?;
    let all = points.pop().expect("one point");
    let pool = Pool::new(all, plan.params.sim.length());
    let text = super::headway::report(&plan, &pool).text_in(format, units)?;
    write_out(args.output.as_deref(), text.as_bytes())?;
    Ok(())
}

/// The plan of a detector list's file, its shard unset, and its shard:
/// the sites' params go through `headway`'s own validation with the list
/// of their sites as `--detector`, and each site's must be what that plan
/// writes for it (the same run, its own site).
fn sites_plan(
    name: &str,
    file: &SitesFile,
    format: Format,
) -> Result<(super::headway::Plan, Shard), BadInput> {
    let Some(first) = file.detectors.first() else {
        return Err(bad(name, "a detector list with no detectors"));
    };
    let mut wire = first.params.clone();
    let sites: Vec<&str> = file
        .detectors
        .iter()
        .map(|d| d.params.detector.as_str())
        .collect();
    wire.detector = sites.join(",");
    let plan = super::headway::plan(&headway_args(&wire))
        .map_err(|e| bad(name, format_args!("params are not a valid run: {e}")))?;
    let Some(list) = plan.sites.clone() else {
        return Err(bad(
            name,
            "a detector list of one site (a list has two or more: a lone detector's report has params at the top)",
        ));
    };
    for (i, (d, &j)) in file.detectors.iter().zip(&list).enumerate() {
        let mut site = plan.params.clone();
        site.detector = DetectorMode::Site(j);
        same_as_written(&format!("{name} detectors[{i}]"), &d.params, &site.wire())?;
    }
    let shard = plan.params.shard.unwrap_or(Shard { k: 0, n: 1 });
    let mut whole = plan.params;
    whole.shard = None;
    let run = super::headway::Plan {
        params: whole,
        bins: plan.bins,
        format,
        sites: Some(list),
    };
    Ok((run, shard))
}

/// `merge` of detector lists: every file the same list of the same run,
/// each site's replicas checked as a lone detector's are; the merged
/// report is the unsharded list's (written as `headway` writes it).
fn merge_sites(reads: &[Read], args: &MergeArgs, units: Units) -> anyhow::Result<()> {
    let format = args.format.unwrap_or(Format::Json);
    // Per site (the points), the run's replicas.
    let mut shards = shard::PointShards::new();
    for r in reads {
        let file: SitesFile = parse(r)?;
        let (run, shard) = sites_plan(&r.name, &file, format)?;
        shards.same_as_first(&run, |f0, p0, run| {
            let list = |p: &super::headway::Plan| {
                let s = p.sites.as_deref().unwrap_or_default();
                s.iter().map(u32::to_string).collect::<Vec<_>>().join(",")
            };
            if p0.sites != run.sites {
                return Err(bad(
                    &r.name,
                    format_args!(
                        "a different --detector list from {f0}: {}, not {}",
                        cut(&list(run)),
                        cut(&list(p0))
                    ),
                ));
            }
            same_run(&r.name, f0, &p0.params, &run.params)
        })?;
        let mut sharded = run.params.clone();
        sharded.shard = Some(shard);
        let held = super::headway::Plan {
            params: sharded,
            bins: run.bins,
            format,
            sites: None,
        };
        let sites = run.sites.clone().unwrap_or_default();
        for (d, &j) in file.detectors.iter().zip(&sites) {
            check_replicas(&r.name, &held, DetectorMode::Site(j), &d.replica_data)?;
        }
        let per_site = file.detectors.into_iter().map(|d| d.replica_data);
        shards.add(&r.name, run, shard, per_site);
    }
    let (_, plan, per_site) = shards.finish()?;
    let text = super::headway::sites_report_of(&plan, per_site).text_in(format, units)?;
    write_out(args.output.as_deref(), text.as_bytes())?;
    Ok(())
}
