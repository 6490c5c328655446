//! Brute force the oracles share: every configuration of a small ring, as a
//! bit mask, written here from the rule alone (the library's enumerations
//! are not used, so a test against them is a test).

/// Every configuration of `n` vehicles on `l` sites (bit i = site i), in
/// increasing order.
pub fn configurations(l: u32, n: u32) -> Vec<u32> {
    (0u32..1 << l).filter(|c| c.count_ones() == n).collect()
}

/// Sites whose vehicle has an empty site in front (bit i + 1 mod l clear).
pub fn movers(c: u32, l: u32) -> Vec<u32> {
    (0..l)
        .filter(|&i| c >> i & 1 == 1 && c >> ((i + 1) % l) & 1 == 0)
        .collect()
}
