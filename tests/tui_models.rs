//! The explorer with the three models: the model key, VDR's p0 keys, the
//! ASEP's exact curve, its speed in time units, export and the screens.

use crate::util::{explorer_options, screen, scripted, terminal_text};
use ns_tui::params::{Init, Model, SimParams};
use ns_tui::theory::{Curve, asep};
use ns_tui::tui::Options;
use ns_tui::tui::app::{App, Overlay, TMAX};
use ns_tui::tui::keymap::Action;
use std::time::Duration;

fn app(vmax: u64, p: f64, c: f64, model: Model, dir: &std::path::Path) -> App {
    let params = SimParams::new(vmax, p, c, 1000, 1, Init::Random)
        .unwrap()
        .with_model(model)
        .unwrap();
    App::new(Options {
        params,
        theme: ns_tui::tui::theme::Palette::Dark,
        ..explorer_options(dir)
    })
}

#[test]
fn model_key_cycles_ns_vdr_asep_and_p0_keys_act_on_vdr_only() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app(1, 0.5, 0.25, Model::Ns, dir.path());
    a.apply(Action::RestBrakeUp);
    assert!(
        a.last_status().unwrap().contains("VDR model only"),
        "{:?}",
        a.last_status()
    );
    a.apply(Action::Model);
    assert_eq!(
        a.sim.params.model(),
        Model::Vdr {
            p0: Model::DEFAULT_P0
        }
    );
    assert!(screen(&a, 120, 40).contains("vdr  p0 0.50"));
    a.apply(Action::RestBrakeUp);
    a.apply(Action::RestBrakeUp);
    assert_eq!(a.sim.params.model(), Model::Vdr { p0: 0.6 });
    a.apply(Action::RestBrakeDown);
    assert_eq!(a.sim.params.model(), Model::Vdr { p0: 0.55 });
    // No theory for VDR: the fit is drawn.
    assert_eq!(a.view.overlay, Overlay::Fit);
    a.apply(Action::Model);
    assert_eq!(a.sim.params.model(), Model::Asep);
    assert_eq!(a.view.overlay, Overlay::Theory(Curve::AsepExact));
    assert!(screen(&a, 120, 40).contains("model    asep  M: next"));
    a.apply(Action::Model);
    assert_eq!(a.sim.params.model(), Model::Ns);
    assert_eq!(a.view.overlay, Overlay::Theory(Curve::Ring));
}

#[test]
fn the_asep_is_skipped_when_vmax_is_above_one() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app(5, 0.5, 0.25, Model::Vdr { p0: 0.5 }, dir.path());
    a.apply(Action::Model);
    assert_eq!(a.sim.params.model(), Model::Ns);
    let status = a.last_status().unwrap().to_string();
    assert!(
        status.contains("skipped asep") && status.contains("--vmax 1"),
        "{status}"
    );
}

#[test]
fn asep_histogram_follows_the_exact_curve_and_exports_its_schema() {
    let dir = tempfile::tempdir().unwrap();
    let (p, c) = (0.5, 0.25);
    let mut a = app(1, p, c, Model::Asep, dir.path());
    a.advance(4000);
    // The curve at t is the exact law of this ring over (t−1, t].
    let curve = a.sim.stats.curve.clone().unwrap();
    assert_eq!(curve.len(), TMAX as usize + 1);
    let (l, n) = (a.sim.params.length(), a.sim.params.vehicles());
    let ring = asep::asep_ring_bins(1.0 - p, l, n, 1.0, TMAX as usize);
    for t in [1usize, 5, 20] {
        assert_eq!(curve[t], ring[t - 1]);
        // Within 1/L of the infinite ring's law.
        let inf = asep::survival(1.0 - p, c, t as f64 - 1.0) - asep::survival(1.0 - p, c, t as f64);
        assert!((curve[t] - inf).abs() < 1.0 / l as f64, "{t}");
    }
    // The bars: ~3·10⁵ headways; P(t) ≤ 0.05 per bin, so even with
    // correlations (errors a few times the multinomial 4·10⁻⁴) the largest
    // deviation is far below 0.01, while a shift by one bin gives > 0.01.
    let d = a.sim.stats.distance.unwrap();
    assert!(d < 0.006, "max |sim − exact| = {d}");
    let shifted = (1..TMAX as usize)
        .map(|t| (a.sim.ring.histogram().probability(t) - curve[t + 1]).abs())
        .fold(0.0, f64::max);
    assert!(
        shifted > 0.006,
        "a shifted curve is not told apart: {shifted}"
    );
    let text = screen(&a, 120, 40);
    assert!(
        text.contains("ASEP exact") && text.contains("time "),
        "{text}"
    );
    a.apply(Action::Export);
    let csv = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "csv"))
        .unwrap();
    assert!(
        csv.file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .starts_with("ns-tui_asep_")
    );
    let body = std::fs::read_to_string(&csv).unwrap();
    assert!(
        body.starts_with("t,count,simulated,stderr,exact,ring\n1.0,"),
        "{}",
        &body[..60]
    );
    assert_eq!(body.lines().count(), TMAX as usize + 1);
    let json = std::fs::read_to_string(csv.with_extension("json")).unwrap();
    assert!(json.contains("\"model\": \"asep\"") && json.contains("\"bin\": 1.0"));
}

/// The ASEP runs in continuous time: its speed reads time units per
/// second, in the panel and in the message of a speed key.
#[test]
fn the_asep_speed_reads_units_per_second() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app(1, 0.5, 0.25, Model::Asep, dir.path());
    let t = scripted(&mut a, vec![], Duration::from_secs(3));
    let text = terminal_text(&t);
    assert!(text.contains("units/s"), "{text}");
    assert!(!text.contains("steps/s"), "{text}");
    a.apply(Action::Faster);
    assert!(a.last_status().unwrap().contains("200 units/s"));
}

#[test]
fn screens_of_vdr_and_asep() {
    let dir = tempfile::tempdir().unwrap();
    // VDR at small p: compact jams in free flow (the long red bands).
    let mut vdr = app(5, 0.01, 0.2, Model::Vdr { p0: 0.5 }, dir.path());
    vdr.advance(3000);
    insta::assert_snapshot!("vdr_120x40", screen(&vdr, 120, 40));
    let mut asep = app(1, 0.5, 0.25, Model::Asep, dir.path());
    asep.advance(2000);
    insta::assert_snapshot!("asep_120x40", screen(&asep, 120, 40));
}

#[test]
fn prompt_sets_the_model_and_p0_with_the_command_line_messages() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app(1, 0.5, 0.25, Model::Ns, dir.path());
    a.run_command("p0 0.3");
    assert!(
        a.last_status()
            .unwrap()
            .contains("--p0 applies only to --model vdr")
    );
    a.run_command("model vdr");
    a.run_command("p0 0.3");
    assert_eq!(a.sim.params.model(), Model::Vdr { p0: 0.3 });
    a.run_command("p0 1.5");
    assert!(
        a.last_status()
            .unwrap()
            .contains("--p0 must be a probability in [0, 1]")
    );
    a.run_command("vmax 3");
    a.run_command("model asep");
    assert!(
        a.last_status()
            .unwrap()
            .contains("--model asep needs --vmax 1")
    );
    a.run_command("vmax 1");
    a.run_command("model asep");
    assert_eq!(a.sim.params.model(), Model::Asep);
    // Changing L keeps the model.
    a.run_command("L 2000");
    assert_eq!(
        (a.sim.params.model(), a.sim.params.length()),
        (Model::Asep, 2000)
    );
    a.run_command("model tasep");
    assert!(
        a.last_status()
            .unwrap()
            .contains("--model must be ns, vdr or asep")
    );
}

/// On a tiny ring at Vmax 3 the explorer draws the exact law of the ring's
/// chain, labelled as the Vmax 1 ring law is, scores the histogram against
/// it and shows the ring's exact flow; VDR too. A tiny ring whose chain is
/// too large to solve between two frames says so instead.
#[test]
fn a_tiny_ring_at_vmax_3_gets_its_exact_law() {
    let dir = tempfile::tempdir().unwrap();
    let tiny = |vmax, c, model| {
        let params = SimParams::new(vmax, 0.5, c, 12, 1, Init::Random)
            .unwrap()
            .with_model(model)
            .unwrap();
        App::new(Options {
            params,
            theme: ns_tui::tui::theme::Palette::Dark,
            ..explorer_options(dir.path())
        })
    };
    let mut a = tiny(3, 0.25, Model::Ns);
    assert_eq!(a.view.overlay, Overlay::Theory(Curve::Ring));
    let rule = ns_tui::theory::chain::ChainRule::new(12, 3, 3, 0.5, Model::Ns).unwrap();
    let law = ns_tui::theory::chain::Chain::solve(&rule)
        .unwrap()
        .headway_law(TMAX)
        .unwrap();
    assert_eq!(a.sim.curve(Curve::Ring), Some(&law[..]));
    a.sim.advance(3000);
    a.sim.refresh_stats(a.view.overlay);
    assert!(a.sim.ring_flow.is_some());
    let text = screen(&a, 120, 40);
    assert!(text.contains("exact L 12"), "{text}");
    let vdr = tiny(2, 0.25, Model::Vdr { p0: 0.6 });
    assert_eq!(vdr.view.overlay, Overlay::Theory(Curve::Ring));
    // 6 vehicles at Vmax 5: 24 608 states, for `ns-tui theory`, not here.
    let big = tiny(5, 0.5, Model::Ns);
    assert_eq!(big.sim.curve(Curve::Ring), None);
    let text = screen(&big, 120, 40);
    assert!(text.contains("exact chain too large here"), "{text}");
}

/// Without an exact J(c) (VDR), the fundamental diagram's legend says so
/// whole at 80 columns, the parameters left to the stats panel beside it;
/// wider, with them.
#[test]
fn the_fundamental_legend_without_a_curve_is_whole_at_80_columns() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app(2, 0.5, 0.25, Model::Vdr { p0: 0.5 }, dir.path());
    a.apply(Action::Fundamental);
    // Once measured, the point's "@ now" takes the room of the parameters.
    a.advance(2000);
    let narrow = screen(&a, 80, 24);
    assert!(narrow.contains("│@ now no exact curve "), "{narrow}");
    assert!(!narrow.contains("no exact c…"), "{narrow}");
    let wide = screen(&a, 120, 40);
    assert!(
        wide.contains("@ now VDR p0 0.50, Vmax 2, p 0.50: no exact curve"),
        "{wide}"
    );
}
