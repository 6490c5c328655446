//! `sweep --alphas` on an open road: current and bulk density against the
//! entry probability at a fixed exit probability, the exact phase, current
//! and bulk density beside each row. Tolerances are 3 standard errors from
//! the spread of 8 independent replicas (Student's t with 7 degrees of
//! freedom exceeds 3 with probability 0.02 per check; the seed is fixed).

use crate::util::ns;
use serde_json::Value;

/// p = 0.5 (α_c = 1 − √0.5 = 0.293), β = 0.6: α = 0.1 and 0.2 in the
/// low-density phase, where the finite road's current and bulk density are
/// the L → ∞ values to far below the errors at L = 400.
#[test]
fn the_current_and_bulk_density_follow_the_exact_ones_against_alpha() {
    let args = [
        "sweep",
        "--boundary",
        "open",
        "--beta",
        "0.6",
        "--alphas",
        "0.1,0.2",
        "--p",
        "0.5",
        "--length",
        "400",
        "--warmup",
        "8000",
        "--steps",
        "20000",
        "--replicas",
        "8",
        "--format",
        "json",
    ];
    let v: Value = serde_json::from_str(&ns(args).stdout()).unwrap();
    assert_eq!(v["params"]["alphas"], serde_json::json!([0.1, 0.2]));
    assert_eq!(v["params"]["boundary"], "open");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let f = |r: &Value, k: &str| r[k].as_f64().unwrap();
    for (r, alpha) in rows.iter().zip([0.1, 0.2]) {
        assert_eq!(f(r, "alpha"), alpha);
        assert_eq!(r["phase"], "low-density");
        // ERS: ρ = α(1−α)/(q−α²), J = α(q−α)/(q−α²), q = 1 − p.
        let q: f64 = 0.5;
        let (rho, j) = (
            alpha * (1.0 - alpha) / (q - alpha * alpha),
            alpha * (q - alpha) / (q - alpha * alpha),
        );
        assert!((f(r, "exact_flow") - j).abs() < 1e-12);
        assert_eq!(r["exact_at_length"], "infinite");
        assert!((f(r, "exact_bulk_density") - rho).abs() < 1e-12);
        let (flow, se) = (f(r, "flow"), f(r, "flow_stderr"));
        assert!(
            (flow - j).abs() <= 3.0 * se,
            "α {alpha}: J {flow} ± {se} vs {j}"
        );
        let (d, dse) = (f(r, "bulk_density"), f(r, "bulk_density_stderr"));
        assert!(
            dse > 0.0 && (d - rho).abs() <= 3.0 * dse,
            "α {alpha}: ρ {d} ± {dse} vs {rho}"
        );
    }
    // The transition: the current grows with α in the low-density phase.
    assert!(f(&rows[1], "flow") > f(&rows[0], "flow") + 0.02);
    // The CSV has the same columns, the open road's after the ring's.
    let csv_args: Vec<&str> = args[..args.len() - 2].to_vec();
    let csv = ns(&csv_args).stdout();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("density,alpha,samples,"), "{header}");
    assert!(
        header.contains(
            ",exact_flow,exact_at_length,phase,bulk_density,bulk_density_stderr,exact_bulk_density,"
        ),
        "{header}"
    );
}
