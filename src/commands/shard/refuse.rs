//! Refusing files that are not the parts of one whole run: params a run
//! would not write, params that differ from the first file's, and sets of
//! shards with one missing or given twice.

use super::read::{bad, cut};
use crate::input::{BadInput, printable};
use ns_tui::measure::ReplicaStats;
use ns_tui::params::Shard;
use std::collections::BTreeMap;

/// The shard files of one (point, replica) run, added one by one once each
/// is checked: the first file's plan, which every other must match, each
/// file's shard, and per point the replicas of all files.
pub struct PointShards<P> {
    first: Option<(String, P)>,
    parts: Vec<(Shard, String)>,
    per_point: Vec<Vec<ReplicaStats>>,
}

impl<P> PointShards<P> {
    pub fn new() -> Self {
        PointShards {
            first: None,
            parts: Vec::new(),
            per_point: Vec::new(),
        }
    }

    /// Refuses `plan` (its shard unset) unless it is the first file's run:
    /// `same(first file, its plan, plan)`; the first file has none to match.
    pub fn same_as_first(
        &self,
        plan: &P,
        same: impl FnOnce(&str, &P, &P) -> Result<(), BadInput>,
    ) -> Result<(), BadInput> {
        match &self.first {
            Some((f0, p0)) => same(f0, p0, plan),
            None => Ok(()),
        }
    }

    /// Adds `file`, shard `shard` of the run `plan`, with per point its
    /// replicas; `plan` has passed [`Self::same_as_first`].
    pub fn add(
        &mut self,
        file: &str,
        plan: P,
        shard: Shard,
        per_point: impl IntoIterator<Item = Vec<ReplicaStats>>,
    ) {
        match &self.first {
            None => {
                self.per_point = per_point.into_iter().collect();
                self.first = Some((file.to_string(), plan));
            }
            // Equal plans have equal points.
            Some(_) => {
                for (all, these) in self.per_point.iter_mut().zip(per_point) {
                    all.extend(these);
                }
            }
        }
        self.parts.push((shard, file.to_string()));
    }

    /// The whole run, if every shard is there once: the first file, its
    /// plan, and per point the replicas of all files.
    pub fn finish(self) -> Result<(String, P, Vec<Vec<ReplicaStats>>), BadInput> {
        complete(&self.parts)?;
        let (f0, plan) = self.first.expect("at least one file");
        Ok((f0, plan, self.per_point))
    }
}

/// Refuses `theirs` unless its JSON equals that of `ours`: at the first key
/// whose values differ, the error of `file` is `say(key, our value, their
/// value)` (values shown cut; a key only one side has is "absent" on the
/// other, a missing value of ours `null`).
fn refuse_difference<T: serde::Serialize>(
    file: &str,
    ours: &T,
    theirs: &T,
    say: impl FnOnce(&str, &str, &str) -> String,
) -> Result<(), BadInput> {
    let a = serde_json::to_value(ours).expect("params serialise");
    let b = serde_json::to_value(theirs).expect("params serialise");
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return Ok(());
    };
    let null = serde_json::Value::Null;
    let difference = a
        .iter()
        .map(|(k, va)| (k, va, b.get(k).unwrap_or(&null)))
        .find(|(_, va, vb)| va != vb)
        .map(|(k, va, vb)| (k, va.to_string(), vb.to_string()))
        .or_else(|| {
            let k = b.keys().find(|k| !a.contains_key(*k))?;
            Some((k, "absent".into(), b[k].to_string()))
        });
    match difference {
        Some((key, va, vb)) => Err(bad(file, say(key, &cut(&va), &cut(&vb)))),
        None => Ok(()),
    }
}

/// Refuses `given` params (as read) unless they are exactly what the
/// validated ones write: a value the command would have changed (a vehicle
/// count the density does not give, a p0 outside VDR) is an edited file.
pub fn same_as_written<T: serde::Serialize>(
    file: &str,
    given: &T,
    written: &T,
) -> Result<(), BadInput> {
    refuse_difference(file, written, given, |key, ours, theirs| {
        format!("params.{key} is {theirs}, but the other parameters give {ours} (an edited file?)")
    })
}

/// Refuses params that differ (apart from `shard`) from the first file's.
pub fn same_run<T: serde::Serialize>(
    file: &str,
    first_file: &str,
    first: &T,
    this: &T,
) -> Result<(), BadInput> {
    refuse_difference(file, first, this, |key, ours, theirs| {
        format!("different parameters from {first_file}: params.{key} is {theirs}, not {ours}")
    })
}

/// Shards `0..n` not among `have` (by K), and those given twice, as a
/// message naming them, or `None` when every shard is there once.
pub fn missing_or_twice(n: u64, have: &[(Shard, String)]) -> Option<String> {
    let mut by_k: BTreeMap<u64, &str> = BTreeMap::new();
    for (s, file) in have {
        if let Some(first) = by_k.insert(s.k, file) {
            return Some(format!("shard {s} is given twice ({first} and {file})"));
        }
    }
    let count = n - by_k.len() as u64;
    if count == 0 {
        return None;
    }
    // The first few (found within #files + 10 of the start).
    let first: Vec<String> = (0..n)
        .filter(|k| !by_k.contains_key(k))
        .take(10)
        .map(|k| k.to_string())
        .collect();
    let list = if count > 10 {
        format!("{}, … ({count} in all)", first.join(", "))
    } else {
        first.join(", ")
    };
    let rerun = if count == 1 {
        format!("rerun it with `--shard {}/{n}`", first[0])
    } else {
        format!("rerun each with `--shard K/{n}`")
    };
    Some(format!(
        "shard{} K = {list} of N = {n} missing: {rerun}",
        if count > 1 { "s" } else { "" },
    ))
}

/// Every file a shard of the same N, every K once.
pub fn complete(parts: &[(Shard, String)]) -> Result<(), BadInput> {
    let (s0, f0) = &parts[0];
    if let Some((s, f)) = parts.iter().find(|(s, _)| s.n != s0.n) {
        return Err(bad(
            f,
            format_args!("shard {s} is not one of the {} shards of {f0} ({s0})", s0.n),
        ));
    }
    match missing_or_twice(s0.n, parts) {
        Some(msg) => Err(BadInput::new(printable(&msg))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn message(r: Result<(), BadInput>) -> String {
        r.expect_err("refused").to_string()
    }

    /// The first differing key is named with the file's value ("theirs")
    /// and the one expected ("ours"), a key on one side only is "absent" on
    /// the other, and equal params pass.
    #[test]
    fn differences_name_the_key_and_both_values() {
        let (ours, theirs) = (json!({"a": 1, "b": 2}), json!({"a": 1, "b": 3}));
        assert!(same_run("f", "g", &ours, &ours).is_ok());
        assert_eq!(
            message(same_run("f", "g", &ours, &theirs)),
            "f: different parameters from g: params.b is 3, not 2"
        );
        assert_eq!(
            message(same_as_written("f", &theirs, &ours)),
            "f: params.b is 3, but the other parameters give 2 (an edited file?)"
        );
        let extra = json!({"a": 1, "b": 2, "c": "x"});
        assert_eq!(
            message(same_run("f", "g", &ours, &extra)),
            "f: different parameters from g: params.c is \"x\", not absent"
        );
        assert_eq!(
            message(same_run("f", "g", &extra, &ours)),
            "f: different parameters from g: params.c is null, not \"x\""
        );
    }
}
