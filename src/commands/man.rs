//! The manual page's own sections, beside the ones clap_mangen renders
//! from the command line's definitions: the explorer's KEYS (from the
//! bindings in force, as the `?` popup), and ENVIRONMENT, FILES and
//! EXAMPLES.

use ns_tui::tui::keymap::{KEYMAP, Keymap};
use ns_tui::tui::settings::CONFIG_ENV;

/// `text` safe in roff: backslashes and hyphens escaped, and a leading `.`
/// or `'` (a request) made literal.
pub fn roff(text: &str) -> String {
    let s = text.replace('\\', "\\e").replace('-', "\\-");
    if s.starts_with('.') || s.starts_with('\'') {
        format!("\\&{s}")
    } else {
        s
    }
}

/// A tagged paragraph: `tag` in bold, then `body`.
fn item(tag: &str, body: &str) -> String {
    format!(".TP\n\\fB{}\\fR\n{}\n", roff(tag), roff(body))
}

/// KEYS: every binding, keys as bound by `keys` (the settings file's, if
/// it changes any), in the popup's order; `from` names the file read.
pub fn keys_section(keys: &Keymap, from: Option<&str>) -> String {
    let mut out = String::from(".SH KEYS\n");
    out += &roff(&match from {
        Some(file) => {
            format!("The explorer's keys as bound by {file} (the ? popup lists the same). ")
        }
        None => "The explorer's keys (the ? popup lists the same). ".to_string(),
    });
    out += "A [keys] table in the settings file (see FILES) rebinds them. \
            * marks a change that restarts the run with a visible warm\\-up.\n";
    for (i, b) in KEYMAP.iter().enumerate() {
        out += &item(keys.label(i), b.help);
    }
    out
}

/// ENVIRONMENT, FILES and EXAMPLES.
pub fn closing_sections() -> String {
    let mut out = String::from(".SH ENVIRONMENT\n");
    for (var, what) in [
        (
            "NO_COLOR",
            "Set and not empty: no colour (the mono theme). --theme beats it; it beats the settings file's theme.",
        ),
        (
            "COLORFGBG",
            "\"fg;bg\" as rxvt and Konsole set it: a light bg (7, 9 to 15) gives the light theme when the terminal does not answer the background query (OSC 11).",
        ),
        (
            CONFIG_ENV,
            "The settings file to read instead of the usual one (see FILES); it must exist.",
        ),
        (
            "XDG_CONFIG_HOME",
            "Where the usual settings file is looked for (default ~/.config).",
        ),
        (
            "NS_TUI_MAX_MEMORY",
            "A cap on the memory a command may plan to use: bytes, or with a K, M or G suffix (8G, 512M).",
        ),
        (
            "RAYON_NUM_THREADS",
            "Worker threads for replicas and sweeps (default: one per core); results do not depend on it.",
        ),
        (
            "TERM",
            "dumb: the explorer refuses to start (no cursor addressing), and never queries the terminal.",
        ),
    ] {
        out += &item(var, what);
    }
    out += ".SH FILES\n";
    out += &item(
        "$XDG_CONFIG_HOME/ns-tui/config.toml",
        "The explorer's settings (theme, mouse, fps, speed and a [keys] table), read at start and never written. ns-tui config prints the settings in force in this form, with comments, to copy from; --config FILE reads another file, --no-config none. A bad file is refused with its path, line and setting.",
    );
    out += ".SH EXAMPLES\n";
    for (cmd, what) in [
        (
            "ns-tui",
            "The explorer at the defaults (NS, Vmax 1, p 0.5, c 0.25): ? lists the keys, q quits.",
        ),
        (
            "ns-tui --vmax 5 --density 0.3 --length 2000",
            "The explorer at Vmax 5.",
        ),
        (
            "ns-tui theory --p 0.5 --density 0.25 --tmax 20",
            "The paper's headway distributions for Vmax 1, as CSV.",
        ),
        (
            "ns-tui headway --vmax 5 --density 0.3 --replicas 8 --format json -o run.json",
            "A measured P(t) with its errors from 8 independent rings, written atomically.",
        ),
        (
            "ns-tui figures --out figs",
            "The paper's Figs. 1a, 1b, 2 and 3 as CSV and SVG.",
        ),
        (
            "ns-tui config > ~/.config/ns-tui/config.toml",
            "Start a settings file from the settings in force.",
        ),
        (
            "ns-tui completions bash > ~/.local/share/bash-completion/completions/ns-tui",
            "Bash completion.",
        ),
    ] {
        out += &format!(".TP\n.B {}\n{}\n", roff(cmd), roff(what));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roff_escapes_what_roff_would_read_as_requests() {
        assert_eq!(roff("."), "\\&.");
        assert_eq!(roff("-"), "\\-");
        assert_eq!(roff("a\\b"), "a\\eb");
        assert_eq!(roff("'x"), "\\&'x");
    }
}
