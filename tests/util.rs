//! Helpers shared by the test modules: running the binary (a builder in the
//! style of ripgrep's `TestCommand`), drawing the explorer, small statistics.

use std::ffi::OsStr;
use std::io::Write;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use ns_tui::params::{Init, SimParams};
use ns_tui::tui::Options;
use ns_tui::tui::theme::Palette;
use ratatui::Terminal;
use ratatui::backend::TestBackend;

/// The built `ns-tui`.
pub const BIN: &str = env!("CARGO_BIN_EXE_ns-tui");

/// Variables that change what the program writes: a test sets the ones it
/// means, so the shell the suite runs in cannot change a result.
/// (`RAYON_NUM_THREADS` stays: the output does not depend on it, and it
/// lets a busy machine run the suite on fewer cores.)
const SCRUBBED: [&str; 6] = [
    "NO_COLOR",
    "COLORFGBG",
    "NS_TUI_CONFIG",
    "NS_TUI_MAX_MEMORY",
    "NS_TUI_NAMED_TEMP",
    "NS_TUI_TEST_COMMIT_PAUSE_MS",
];

/// A configuration directory that does not exist.
pub const NO_CONFIG_DIR: &str = "/nonexistent/ns-tui-test-config";

/// `program` in the environment every test starts from: [`SCRUBBED`]
/// removed, no settings file in the usual place (whatever the user running
/// the suite keeps in theirs), help wrapped at 100 columns (clap reads
/// `COLUMNS`).
fn hermetic(program: impl AsRef<OsStr>) -> Command {
    let mut cmd = Command::new(program);
    for var in SCRUBBED {
        cmd.env_remove(var);
    }
    cmd.env("XDG_CONFIG_HOME", NO_CONFIG_DIR);
    cmd.env("COLUMNS", "100");
    cmd
}

/// `ns-tui ARGS`, to be run by one of [`TestCommand`]'s methods.
pub fn ns<A: AsRef<OsStr>>(args: impl IntoIterator<Item = A>) -> TestCommand {
    let mut cmd = TestCommand::new();
    cmd.args(args);
    cmd
}

/// A command to run and check: `ns-tui`, or a shell script that runs it.
pub struct TestCommand {
    cmd: Command,
    stdin: Input,
    /// Whether stdout, stderr were sent elsewhere than to a pipe.
    redirected: (bool, bool),
}

impl TestCommand {
    /// `ns-tui` with no arguments yet.
    pub fn new() -> TestCommand {
        TestCommand::of(hermetic(BIN))
    }

    fn of(cmd: Command) -> TestCommand {
        TestCommand {
            cmd,
            stdin: Input::Empty,
            redirected: (false, false),
        }
    }

    /// `sh -c SCRIPT` with `$0` the built `ns-tui`, so a test can use the
    /// shell's own redirections (`3>>log`, `>&-`, `umask`) as a user would:
    /// `exec "$0" theory >&-`.
    pub fn shell(script: &str) -> TestCommand {
        let mut cmd = hermetic("sh");
        cmd.arg("-c").arg(script).arg(BIN);
        TestCommand::of(cmd)
    }

    pub fn arg(&mut self, arg: impl AsRef<OsStr>) -> &mut TestCommand {
        self.cmd.arg(arg);
        self
    }

    pub fn args<A: AsRef<OsStr>>(&mut self, args: impl IntoIterator<Item = A>) -> &mut TestCommand {
        self.cmd.args(args);
        self
    }

    pub fn env(&mut self, key: &str, value: impl AsRef<OsStr>) -> &mut TestCommand {
        self.cmd.env(key, value);
        self
    }

    pub fn current_dir(&mut self, dir: impl AsRef<Path>) -> &mut TestCommand {
        self.cmd.current_dir(dir);
        self
    }

    /// Bytes fed to standard input (from a thread, so a large input cannot
    /// deadlock against a full stdout pipe).
    pub fn stdin(&mut self, bytes: impl Into<Vec<u8>>) -> &mut TestCommand {
        self.stdin = Input::Bytes(bytes.into());
        self
    }

    /// Standard input from `from` (a file, or a pipe the test writes to
    /// itself after [`TestCommand::spawn`]).
    pub fn stdin_from(&mut self, from: impl Into<Stdio>) -> &mut TestCommand {
        self.stdin = Input::Given(from.into());
        self
    }

    /// Standard output sent to `to` (a file, `/dev/full`...) instead of
    /// captured.
    pub fn stdout_to(&mut self, to: impl Into<Stdio>) -> &mut TestCommand {
        self.cmd.stdout(to);
        self.redirected.0 = true;
        self
    }

    /// Standard error sent to `to` instead of captured.
    pub fn stderr_to(&mut self, to: impl Into<Stdio>) -> &mut TestCommand {
        self.cmd.stderr(to);
        self.redirected.1 = true;
        self
    }

    /// The command underneath, for what the builder does not say (a
    /// `pre_exec` hook that changes what the process inherits).
    pub fn cmd(&mut self) -> &mut Command {
        &mut self.cmd
    }

    /// Starts the command, stdout and stderr piped unless redirected and
    /// stdin empty unless given, for a test that acts while it runs (a
    /// signal, a reader that goes away).
    pub fn spawn(&mut self) -> Child {
        if !self.redirected.0 {
            self.cmd.stdout(Stdio::piped());
        }
        if !self.redirected.1 {
            self.cmd.stderr(Stdio::piped());
        }
        let bytes = match std::mem::replace(&mut self.stdin, Input::Empty) {
            Input::Empty => {
                self.cmd.stdin(Stdio::null());
                None
            }
            Input::Bytes(b) => {
                self.cmd.stdin(Stdio::piped());
                Some(b)
            }
            Input::Given(s) => {
                self.cmd.stdin(s);
                None
            }
        };
        let mut child = self.cmd.spawn().expect("the command starts");
        if let Some(bytes) = bytes {
            let mut pipe = child.stdin.take().unwrap();
            std::thread::spawn(move || pipe.write_all(&bytes));
        }
        child
    }

    /// Runs the command to its end, whatever its exit status.
    pub fn run(&mut self) -> Outcome {
        let o = self.spawn().wait_with_output().expect("the command runs");
        Outcome::of(format!("{:?}", self.cmd), o)
    }

    /// Standard output of a run that must succeed.
    pub fn stdout(&mut self) -> String {
        self.run().stdout()
    }

    /// Standard output, parsed as JSON, of a run that must succeed.
    pub fn json(&mut self) -> serde_json::Value {
        self.run().json()
    }

    /// Runs the command and checks its exit status is `code`.
    pub fn assert_exit(&mut self, code: i32) -> Outcome {
        let o = self.run();
        o.assert_exit(code);
        o
    }

    /// The one line of a refusal: see [`Outcome::one_line_error`].
    pub fn one_line_error(&mut self, code: i32) -> String {
        self.run().one_line_error(code).to_string()
    }
}

/// What a command reads on standard input.
enum Input {
    Empty,
    Bytes(Vec<u8>),
    Given(Stdio),
}

/// How a command ended: its status, its standard output as bytes and its
/// standard error as text (lossy UTF-8: what a terminal would show).
pub struct Outcome {
    command: String,
    pub status: ExitStatus,
    pub stdout: Vec<u8>,
    pub stderr: String,
}

impl Outcome {
    fn of(command: String, o: std::process::Output) -> Outcome {
        Outcome {
            command,
            status: o.status,
            stdout: o.stdout,
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        }
    }

    /// Panics with the command, its status and its stderr.
    fn fail(&self, what: &str) -> ! {
        panic!(
            "{what}\ncommand: {}\nstatus: {}\nstderr: {}",
            self.command, self.status, self.stderr
        )
    }

    /// Standard output as text; the run must have succeeded.
    pub fn stdout(&self) -> String {
        if !self.status.success() {
            self.fail("the command failed");
        }
        String::from_utf8(self.stdout.clone()).unwrap_or_else(|_| self.fail("stdout is not UTF-8"))
    }

    /// Standard output parsed as JSON; the run must have succeeded.
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.stdout())
            .unwrap_or_else(|e| self.fail(&format!("stdout is not JSON: {e}")))
    }

    /// Checks the exit status is `code`.
    pub fn assert_exit(&self, code: i32) -> &Outcome {
        if self.status.code() != Some(code) {
            self.fail(&format!("expected exit status {code}"));
        }
        self
    }

    /// Whether this is a refusal that names `what`: exit status `code`, one
    /// line on stderr, `error: ` first, `what` in it, no panic, nothing on
    /// stdout. The reason otherwise (for tables that list every failure).
    pub fn refusal(&self, code: i32, what: &str) -> Result<&str, String> {
        let err = self.stderr.as_str();
        if self.status.code() == Some(code)
            && err.lines().count() == 1
            && err.starts_with("error: ")
            && err.contains(what)
            && !err.contains("panicked")
            && self.stdout.is_empty()
        {
            Ok(err.trim_end())
        } else {
            Err(format!(
                "status {:?}, stderr {:?}, {} bytes of stdout (wanted exit {code} and one line with {what:?})",
                self.status.code(),
                err.chars().take(300).collect::<String>(),
                self.stdout.len()
            ))
        }
    }

    /// The one line of a refusal with exit status `code` (see
    /// [`Outcome::refusal`]); a test checks what it says.
    pub fn one_line_error(&self, code: i32) -> &str {
        self.refusal(code, "")
            .unwrap_or_else(|e| self.fail(&format!("not a one-line error: {e}")))
    }
}

/// Runs every case of a table, (arguments, text the one-line refusal must
/// contain), and fails once, listing each case that was not a refusal with
/// exit status 2 naming that text ([`Outcome::refusal`]).
pub fn refuses<S, A, W>(cases: impl IntoIterator<Item = (A, W)>)
where
    S: AsRef<OsStr> + std::fmt::Debug,
    A: AsRef<[S]>,
    W: AsRef<str>,
{
    refusals(None, cases);
}

/// [`refuses`], each case run in `dir`.
pub fn refuses_in<S, A, W>(dir: &Path, cases: impl IntoIterator<Item = (A, W)>)
where
    S: AsRef<OsStr> + std::fmt::Debug,
    A: AsRef<[S]>,
    W: AsRef<str>,
{
    refusals(Some(dir), cases);
}

fn refusals<S, A, W>(dir: Option<&Path>, cases: impl IntoIterator<Item = (A, W)>)
where
    S: AsRef<OsStr> + std::fmt::Debug,
    A: AsRef<[S]>,
    W: AsRef<str>,
{
    let mut failures = Vec::new();
    for (args, want) in cases {
        let args = args.as_ref();
        let mut command = ns(args);
        if let Some(dir) = dir {
            command.current_dir(dir);
        }
        if let Err(e) = command.run().refusal(2, want.as_ref()) {
            failures.push(format!("{args:?}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Waits for `child` (from [`TestCommand::spawn`]), killing it after
/// `limit`: a hang is a failure, not a stuck suite.
pub fn wait_for(mut child: Child, limit: Duration) -> Outcome {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let command = format!("process {}", child.id());
    Outcome::of(command, child.wait_with_output().unwrap())
}

/// Sends `SIG<name>` to `child`, as `kill -<name>` does.
pub fn kill(child: &Child, name: &str) {
    let sent = Command::new("kill")
        .args([format!("-{name}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success(), "kill -{name}");
}

/// The names in `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

/// Mean and standard error of the mean of `xs`.
pub fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// The explorer's options a test starts from: the default ring (Vmax 1,
/// p 0.5, c 0.25, L 1000, seed 1, random start), 300 steps of warm-up,
/// exports into `dir`, monochrome, lattice units, no data. A test names
/// what it changes: `Options { warmup: 0, ..explorer_options(dir) }`.
pub fn explorer_options(dir: &Path) -> Options {
    Options {
        params: SimParams::new(1, 0.5, 0.25, 1000, 1, Init::Random).unwrap(),
        warmup: 300,
        export_dir: dir.to_path_buf(),
        ascii: false,
        theme: Palette::Mono,
        units: Default::default(),
        data: None,
    }
}

/// The explorer's screen at `w`×`h`, as text.
pub fn screen(app: &ns_tui::tui::App, w: u16, h: u16) -> String {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    terminal_text(&t)
}

/// Runs the explorer's event loop on a 120×40 test terminal at 30 fps,
/// with `events` at their times, until `end`; returns the terminal as last
/// drawn.
pub fn scripted(
    app: &mut ns_tui::tui::App,
    events: Vec<(Duration, crossterm::event::Event)>,
    end: Duration,
) -> Terminal<TestBackend> {
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let mut driver = ns_tui::tui::ScriptDriver::new(events, end);
    ns_tui::tui::run_loop(&mut term, app, &mut driver, 30).unwrap();
    term
}

/// What a test terminal shows, as text.
pub fn terminal_text(t: &Terminal<TestBackend>) -> String {
    buffer_text(t.backend().buffer())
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
