//! Brute force for the unit tests: every configuration of a small ring, as
//! a bit mask, from which the exact results are checked by direct
//! enumeration.

/// Every configuration of `n` vehicles on a ring of `l` sites (bit `i` set:
/// site `i` occupied), in increasing order.
pub(crate) fn configurations(l: u32, n: u32) -> Vec<u32> {
    (0u32..1 << l).filter(|c| c.count_ones() == n).collect()
}

/// The sites of `c` whose vehicle has an empty site in front (bit `i + 1`
/// mod `l` clear): the vehicles that can move at Vmax 1.
pub(crate) fn movers(c: u32, l: u32) -> Vec<u32> {
    (0..l)
        .filter(|&i| c >> i & 1 == 1 && c >> ((i + 1) % l) & 1 == 0)
        .collect()
}
