use crate::cli::MergeArgs;
use crate::input::BadInput;
use anyhow::Context;
use ns_tui::measure::{Pool, ReplicaStats};
use ns_tui::report::{AsepReport, HeadwayReport, ReportParams, write_output};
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
    let json = if sim.model().is_continuous() {
        let report = AsepReport::build(&sim, params, &pool);
        super::headway::warn_if_drifting(report.summary.stationarity);
        report.to_json()
    } else {
        let report = HeadwayReport::build(&sim, params, &pool);
        super::headway::warn_if_drifting(report.summary.stationarity);
        report.to_json()
    };
    write_output(args.output.as_deref(), json.as_bytes()).context("--output")?;
    Ok(())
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
