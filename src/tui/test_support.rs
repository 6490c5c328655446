//! Helpers for the explorer's unit tests.

use std::collections::HashSet;
use std::fmt::Debug;
use std::hash::Hash;

/// Fails on the first item of `items` met before, as "{item:?} {what}".
pub fn assert_unique<T: Eq + Hash + Debug>(items: impl IntoIterator<Item = T>, what: &str) {
    let mut seen = HashSet::new();
    for item in items {
        assert!(!seen.contains(&item), "{item:?} {what}");
        seen.insert(item);
    }
}
