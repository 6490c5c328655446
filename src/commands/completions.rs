use crate::cli::CompletionsArgs;
use clap_complete::Shell;

/// The binary's name, as the shells see it.
const BIN: &str = "ns-tui";

/// `ns-tui completions SHELL`: the completion script on stdout.
pub fn completions(args: &CompletionsArgs) -> anyhow::Result<()> {
    let script = script(args.shell);
    ns_tui::io::write_output(None, script.as_bytes())?;
    Ok(())
}

/// What clap_complete's bash script offers for a path: the names `compgen
/// -f` finds.
const PATHS: &str = r#"COMPREPLY=($(compgen -f "${cur}"))"#;

/// The same with a `/` after each directory, and no space after a lone
/// directory, so the path can be completed on into it (the script does not
/// ask readline to treat the names as file names, which would add both).
const PATHS_MARKED: &str = r#"COMPREPLY=($(compgen -f "${cur}"))
                    local i
                    for i in "${!COMPREPLY[@]}"; do [[ -d "${COMPREPLY[i]}" ]] && COMPREPLY[i]+=/; done
                    [[ ${#COMPREPLY[@]} -eq 1 && ${COMPREPLY[0]} == */ ]] && compopt -o nospace 2>/dev/null"#;

/// The script clap_complete generates, with its bash case labels repaired
/// and directories completed with their `/`.
///
/// For a binary name with a hyphen, clap_complete 4.6's bash generator sets
/// `cmd="ns__tui__subcmd__sweep"` when it reads the subcommand but labels
/// that subcommand's options `ns__subcmd__tui__subcmd__sweep)` (it turns the
/// `-` of the whole path into its separator), so no option after a
/// subcommand completes. Renaming the labels to what `cmd` is set to fixes
/// it; once upstream generates matching labels this finds nothing to
/// rename.
fn script(shell: Shell) -> String {
    let mut bytes = Vec::new();
    clap_complete::generate(shell, &mut super::help::command(), BIN, &mut bytes);
    let script = String::from_utf8_lossy(&bytes).into_owned();
    match shell {
        Shell::Bash => {
            let fn_name = BIN.replace('-', "__");
            let wrong = BIN.replace('-', "__subcmd__");
            script
                .replace(
                    &format!("{wrong}__subcmd__"),
                    &format!("{fn_name}__subcmd__"),
                )
                .replace(PATHS, PATHS_MARKED)
        }
        _ => script,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `case "${cmd}"` label of the bash script is a value that the
    /// script assigns to `cmd`, and the reverse.
    #[test]
    fn bash_case_labels_match_the_commands_set() {
        let s = script(Shell::Bash);
        let set: std::collections::BTreeSet<&str> = s
            .lines()
            .filter_map(|l| l.trim().strip_prefix("cmd=\""))
            .filter_map(|l| l.strip_suffix('"'))
            .filter(|c| !c.is_empty())
            .collect();
        let labels: std::collections::BTreeSet<&str> = s
            .lines()
            .filter(|l| l.starts_with("        ns") && l.ends_with(')'))
            .map(|l| l.trim().trim_end_matches(')'))
            .collect();
        assert!(set.contains("ns__tui__subcmd__sweep"), "{set:?}");
        assert_eq!(set, labels);
    }
}
