//! Running many independent runs at once: on every rayon thread, the
//! costliest first, with a progress bar on stderr.

use std::io::Write;

/// A progress bar on stderr, drawn only when stderr is a terminal. Ended
/// by a signal (Ctrl-C) while drawn, it is left as it stands and its line
/// ended, so that what follows (the shell's prompt) starts a line of its
/// own; the bar fills its line to the terminal's width and has no newline
/// of its own.
pub struct Progress {
    bar: indicatif::ProgressBar,
    _on_signal: Option<ns_tui::io::cleanup::Registration>,
}

impl std::ops::Deref for Progress {
    type Target = indicatif::ProgressBar;
    fn deref(&self) -> &indicatif::ProgressBar {
        &self.bar
    }
}

/// A [`Progress`] of `len` runs, labelled `what`.
pub fn progress(len: u64, what: &str) -> Progress {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    // Registered before the bar is first drawn (setting its message draws
    // it), so a signal that comes after a draw always ends the line.
    let on_signal = (!bar.is_hidden()).then(|| {
        let drawn = bar.clone();
        ns_tui::io::cleanup::on_exit_signal(move || {
            drawn.abandon();
            // A finished bar redraws on every tick: a worker still running
            // would draw it again after the newline.
            drawn.set_draw_target(indicatif::ProgressDrawTarget::hidden());
            // A terminal that is gone cannot be written: nothing to end.
            let _ = writeln!(std::io::stderr());
        })
    });
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ~{eta} left",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    Progress {
        bar,
        _on_signal: on_signal,
    }
}

/// Runs `f` on every job on all rayon threads and returns the results in
/// the jobs' order. Jobs start in order of decreasing `cost` and each thread
/// takes the next one when it is free (longest-processing-time-first), so a
/// sweep whose runs differ in size (cost ∝ vehicles) keeps both cores busy to
/// the end instead of leaving one with the largest runs.
pub fn par_map_by_cost<J: Sync, R: Send>(
    jobs: &[J],
    cost: impl Fn(&J) -> u64,
    f: impl Fn(&J) -> R + Sync,
) -> Vec<R> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(cost(&jobs[i])));
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<R>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    rayon::scope(|s| {
        for _ in 0..rayon::current_num_threads().min(jobs.len()) {
            s.spawn(|_| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = order.get(k) else { break };
                    let r = f(&jobs[i]);
                    *results[i].lock().expect("no panics while holding the lock") = Some(r);
                }
            });
        }
    });
    results
        .into_iter()
        .map(|m| {
            m.into_inner()
                .expect("not poisoned")
                .expect("every job ran")
        })
        .collect()
}
