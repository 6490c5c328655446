//! Helpers shared by the test modules: running the binary and small
//! statistics.

use std::process::{Command, Output};

/// Runs `ns-tui` with `args` and waits for it.
pub fn ns(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ns-tui"))
        .args(args)
        .output()
        .expect("runs")
}

/// Standard output of a run that must have succeeded (its stderr otherwise).
pub fn stdout(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// Mean and standard error of the mean of `xs`.
pub fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// A rendered buffer as text, one line per terminal row.
pub fn buffer_text(buf: &ratatui::buffer::Buffer) -> String {
    (0..buf.area.height)
        .map(|y| {
            (0..buf.area.width)
                .map(|x| buf[(x, y)].symbol())
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n")
}
