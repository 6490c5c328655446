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

/// Starts rayon's global thread pool with as many of the wanted threads
/// (`RAYON_NUM_THREADS`, else one per core) as the process can afford,
/// down to no worker thread at all (the calling thread does the work).
/// Without this, rayon starts its pool on first use and panics when a
/// thread cannot be created (exit 101: `RAYON_NUM_THREADS=100000` under an
/// address-space limit, or a process limit of `ulimit -u`).
///
/// Under an address-space limit (`ulimit -v`) the threads' stacks may take
/// at most a quarter of what the limit leaves, with their malloc arenas
/// ([`affordable`]): threads
/// that start but leave no memory to work in end the process in an
/// allocation failure (exit 134) instead. Then, where threads cannot be
/// created (a process limit), the number is halved until a pool starts.
/// Results do not depend on the number of threads: every run draws from
/// its own seeded stream. Returns the number of threads.
pub fn start_pool() -> anyhow::Result<usize> {
    let mut n = wanted_threads().min(affordable());
    while n > 1 && !startable(n) {
        n /= 2;
    }
    if n > 1 || startable(1) {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| {
                anyhow::anyhow!(
                    "cannot start {n} worker threads: {e} (set RAYON_NUM_THREADS lower)"
                )
            })?;
        return Ok(n);
    }
    // No thread can start: the calling thread is the pool.
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .use_current_thread()
        .build_global()
        .map_err(|e| anyhow::anyhow!("cannot start even one worker thread: {e}"))?;
    Ok(1)
}

/// How many threads' stacks fit in a quarter of the address space the
/// limit (`ulimit -v`) leaves to this process; unbounded without a limit.
fn affordable() -> usize {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: getrlimit only writes the plain struct it is given.
        let limit = unsafe {
            let mut r: libc::rlimit = std::mem::zeroed();
            (libc::getrlimit(libc::RLIMIT_AS, &mut r) == 0 && r.rlim_cur != libc::RLIM_INFINITY)
                .then_some(r.rlim_cur)
        };
        let Some(limit) = limit else {
            return usize::MAX;
        };
        let used = std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find_map(|l| l.strip_prefix("VmSize:"))
                    .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            })
            .map_or(0, |kb| kb * 1024);
        // A thread's stack (the runtime's default, or RUST_MIN_STACK), its
        // guard page and signal stack, and the 64 MiB of address space glibc
        // reserves for the malloc arena a new thread may get (one per
        // thread up to 8 per core): an arena that cannot be mapped ends the
        // process in glibc's "failed to register TLS destructor" abort,
        // which no fallback can catch.
        let stack = std::env::var("RUST_MIN_STACK")
            .ok()
            .and_then(|v| v.parse::<u64>().ok())
            .unwrap_or(2 << 20)
            + (64 << 10);
        const ARENA: u64 = 64 << 20;
        let threads = limit.saturating_sub(used) / 4 / (stack + ARENA);
        usize::try_from(threads).unwrap_or(usize::MAX)
    }
    #[cfg(not(target_os = "linux"))]
    usize::MAX
}

/// The number of threads rayon would start by default.
fn wanted_threads() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Whether a pool of `n` threads starts (rayon caps the size at its own
/// limit). Its threads are all gone when this returns (joined), so the
/// global pool then finds their resources free.
fn startable(n: usize) -> bool {
    use std::sync::{Arc, Mutex};
    let handles = Arc::new(Mutex::new(Vec::new()));
    let spawned = handles.clone();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .spawn_handler(move |thread| {
            let h = std::thread::Builder::new().spawn(|| thread.run())?;
            spawned.lock().unwrap_or_else(|e| e.into_inner()).push(h);
            Ok(())
        })
        .build();
    let ok = pool.is_ok();
    drop(pool);
    for h in std::mem::take(&mut *handles.lock().unwrap_or_else(|e| e.into_inner())) {
        let _ = h.join();
    }
    ok
}
