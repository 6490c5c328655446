//! Measuring windows too short to see every headway: the distribution is
//! still right where the window can see (normalised by every crossing),
//! the unseen share is measured with its error and agrees with eq. 18's
//! tail, and stderr and the JSON say so.

use crate::util::ns;

/// A 5-step window from the exact stationary start: headways longer than
/// 4 steps cannot be seen. P(t) must still be right for t ≤ 4 (normalised
/// by every crossing, not by the seen headways), the unseen share must
/// equal eq. 18's tail P(t > 4) within its error, and the tool must say so
/// on stderr and in the JSON.
#[test]
fn a_short_window_is_unbiased_where_it_can_see_and_flagged_beyond() {
    let o = ns([
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "0",
        "--steps",
        "5",
        "--length",
        "4000",
        "--replicas",
        "16",
        "--detector",
        "all",
        "--tmax",
        "20",
        "--format",
        "json",
    ])
    .run();
    let v = o.json();
    let err = &o.stderr;
    assert!(
        err.contains("headways longer than 4 steps cannot be seen"),
        "{err}"
    );
    let s = &v["summary"];
    let tr = &s["truncation"];
    assert_eq!(tr["longest_visible"], 4);
    assert_eq!(tr["ok"], false);
    let rows = v["distribution"].as_array().unwrap();
    let seen: f64 = rows[..=4].iter().map(|r| r["eq18"].as_f64().unwrap()).sum();
    let (share, se) = (
        tr["unseen_share"].as_f64().unwrap(),
        tr["unseen_share_stderr"].as_f64().unwrap(),
    );
    assert!(se > 0.0 && se < 0.02, "{se}");
    let z = (share - (1.0 - seen)) / se;
    assert!(
        z.abs() < 4.0,
        "unseen share {share} ± {se} vs eq. 18 tail {}",
        1.0 - seen
    );
    let mut tested = 0;
    for r in &rows[..=4] {
        let (sim, th, se) = (
            r["simulated"].as_f64().unwrap(),
            r["eq18"].as_f64().unwrap(),
            r["stderr"].as_f64().unwrap(),
        );
        if th == 0.0 {
            assert_eq!(sim, 0.0, "t = {}", r["t"]);
            continue;
        }
        tested += 1;
        assert!(
            (sim - th).abs() < 4.0 * se,
            "t = {}: {sim} ± {se} vs {th}",
            r["t"]
        );
    }
    assert!(tested >= 3);
    // The same start watched long enough misses nothing: no flag at all.
    let o = ns([
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "300",
        "--steps",
        "5",
        "--length",
        "2000",
        "--replicas",
        "2",
        "--format",
        "json",
    ])
    .run();
    let v = o.json();
    assert!(v["summary"].get("truncation").is_none(), "{}", v["summary"]);
    assert!(!o.stderr.contains("warning"), "{}", o.stderr);
}

/// The extreme: one step watched shows no headway at all, and says so.
#[test]
fn a_one_step_window_says_it_saw_nothing() {
    let o = ns([
        "headway",
        "--init",
        "stationary",
        "--warmup",
        "0",
        "--steps",
        "1",
        "--length",
        "500",
        "--replicas",
        "2",
        "--detector",
        "all",
        "--format",
        "json",
    ])
    .run();
    let v = o.json();
    assert_eq!(v["summary"]["samples"], 0);
    assert_eq!(v["summary"]["truncation"]["unseen_share"], 1.0);
    assert_eq!(v["summary"]["truncation"]["ok"], false);
    assert!(o.stderr.contains("cannot be seen"));
}
