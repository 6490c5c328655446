use crate::cli::MergeArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::measure::{Crossing, Pool, ReplicaStats};
use ns_tui::report::{AsepReport, HeadwayReport, InterpolatedReport, ReportParams};
use serde::Deserialize;
use std::collections::BTreeMap;
use thiserror::Error;

/// Shards that do not make up one run: refused, naming the file and what
/// is wrong.
#[derive(Debug, Error)]
pub enum MergeError {
    #[error("{file}: not the JSON of `ns-tui headway --format json` ({reason})")]
    NotAReport { file: String, reason: String },
    #[error("{file}: different parameters from {first}: params.{key} is {theirs}, not {ours}")]
    Params {
        file: String,
        first: String,
        key: String,
        ours: String,
        theirs: String,
    },
    #[error("replica {replica} is in both {a} and {b} (overlapping shards)")]
    Overlap { replica: u64, a: String, b: String },
    #[error("replica {replica} of {total} is in none of the files (missing shard)")]
    Missing { replica: u64, total: u64 },
    #[error("{file}: replica {replica} is inconsistent: {what}")]
    Inconsistent {
        file: String,
        replica: u64,
        what: String,
    },
    #[error("replica {replica} is beyond params.replicas = {total} in {file}")]
    Extra {
        replica: u64,
        total: u64,
        file: String,
    },
}

/// What a shard file must hold; everything else in it is recomputed.
#[derive(Deserialize)]
struct Shard {
    params: ReportParams,
    replica_data: Vec<ReplicaStats>,
}

impl From<MergeError> for BadInput {
    fn from(e: MergeError) -> Self {
        BadInput::new(e.to_string())
    }
}

/// `ns-tui merge`: the union of the shards' replicas, reported exactly as
/// the unsharded run reports them. Refusals are bad input (exit 2).
pub fn merge(args: &MergeArgs) -> anyhow::Result<()> {
    merge_files(args).map_err(|e| match e.downcast::<MergeError>() {
        Ok(m) => BadInput::from(m).into(),
        Err(other) => other,
    })
}

fn merge_files(args: &MergeArgs) -> anyhow::Result<()> {
    let mut first: Option<(String, ReportParams, serde_json::Value)> = None;
    let mut owner: BTreeMap<u64, String> = BTreeMap::new();
    let mut all = Vec::new();
    for path in &args.files {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {name}"))?;
        let shard: Shard = serde_json::from_str(&text).map_err(|e| MergeError::NotAReport {
            file: name.clone(),
            reason: e.to_string(),
        })?;
        let mut params = shard.params;
        params.shard = None;
        let value = serde_json::to_value(&params).expect("params serialise");
        match &first {
            None => first = Some((name.clone(), params.clone(), value)),
            Some((first_name, _, first_value)) => {
                if let Some((key, ours, theirs)) = first_difference(first_value, &value) {
                    return Err(MergeError::Params {
                        file: name,
                        first: first_name.clone(),
                        key,
                        ours,
                        theirs,
                    }
                    .into());
                }
            }
        }
        for r in shard.replica_data {
            if r.replica >= params.replicas {
                return Err(MergeError::Extra {
                    replica: r.replica,
                    total: params.replicas,
                    file: name,
                }
                .into());
            }
            if let Some(what) = inconsistency(&params, &r) {
                return Err(MergeError::Inconsistent {
                    file: name,
                    replica: r.replica,
                    what,
                }
                .into());
            }
            if let Some(a) = owner.insert(r.replica, name.clone()) {
                return Err(MergeError::Overlap {
                    replica: r.replica,
                    a,
                    b: name,
                }
                .into());
            }
            all.push(r);
        }
    }
    let (_, params, _) = first.expect("clap requires at least one file");
    if let Some(k) = (0..params.replicas).find(|k| !owner.contains_key(k)) {
        return Err(MergeError::Missing {
            replica: k,
            total: params.replicas,
        }
        .into());
    }
    let sim = params.sim_params().ok_or_else(|| MergeError::NotAReport {
        file: args.files[0].display().to_string(),
        reason: "its params are not a valid run".into(),
    })?;
    let pool = Pool::new(all, params.length);
    let json = if params.crossing == Some(Crossing::Interpolated) {
        let report = InterpolatedReport::build(params, &pool);
        super::headway::warn_if_drifting(report.summary.stationarity);
        report.to_json()
    } else if sim.model().is_continuous() {
        let report = AsepReport::build(&sim, params, &pool);
        super::headway::warn_if_drifting(report.summary.stationarity);
        report.to_json()
    } else {
        let report = HeadwayReport::build(&sim, params, &pool);
        super::headway::warn_if_drifting(report.summary.stationarity);
        report.to_json()
    };
    super::write_out(args.output.as_deref(), json.as_bytes())?;
    Ok(())
}

/// What makes a replica's statistics impossible for a run of `params`, if
/// anything: they must be what `ns-tui headway` with these parameters writes.
fn inconsistency(params: &ReportParams, r: &ReplicaStats) -> Option<String> {
    let samples: u64 = r.counts.iter().sum::<u64>() + r.overflow;
    let crossings = samples + r.unseen;
    let most_moves = r.steps as u128 * params.vehicles as u128 * params.vmax as u128;
    if r.steps != params.steps {
        Some(format!(
            "steps {}, not params.steps {}",
            r.steps, params.steps
        ))
    } else if r.history != params.warmup {
        Some(format!(
            "history {}, not params.warmup {}",
            r.history, params.warmup
        ))
    } else if r.binned.is_some() {
        // Continuous-time bins: (0, W] holds real headways, and hops are
        // not all counted as headways.
        (samples > r.moves).then(|| format!("{samples} headways but {} hops", r.moves))
    } else if r.counts.first().is_some_and(|&c| c > 0) {
        Some("headways of 0 steps (counts[0] > 0)".into())
    } else if r.counts.len() as u64 > r.history + r.steps {
        Some(format!(
            "a headway of {} steps, longer than the {} steps watched",
            r.counts.len() - 1,
            r.history + r.steps
        ))
    } else if r.counts.last() == Some(&0) {
        Some("counts end in a zero (trailing zeros are dropped)".into())
    } else if r.moves as u128 > most_moves {
        Some(format!(
            "{} moves, more than steps × vehicles × vmax = {most_moves}",
            r.moves
        ))
    } else if (params.detector == "all" && crossings != r.moves) || crossings > r.moves {
        Some(format!(
            "{crossings} headways (counts, overflow and unseen) but {} moves",
            r.moves
        ))
    } else if let Some(h) = r.halves
        && (h[0].steps + h[1].steps != r.steps || h[0].moves + h[1].moves != r.moves)
    {
        Some("its halves do not add up to its steps and moves".into())
    } else {
        None
    }
}

/// The first key whose values differ, with both values.
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
) -> Option<(String, String, String)> {
    let (a, b) = (a.as_object()?, b.as_object()?);
    for (k, va) in a {
        let vb = b.get(k).unwrap_or(&serde_json::Value::Null);
        if va != vb {
            return Some((k.clone(), va.to_string(), vb.to_string()));
        }
    }
    b.keys()
        .find(|k| !a.contains_key(*k))
        .map(|k| (k.clone(), "absent".into(), b[k].to_string()))
}
