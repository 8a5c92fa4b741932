//! The references generated from the code: the scenario-key table (`docs/scenario-keys.md`),
//! the scenario file's JSON Schema (`schema/scenario.schema.json`), the man pages
//! (`docs/man/`), the shell completions and each command's `--help` example. The committed
//! files must be what the binary writes, and a scenario key the types leave without a
//! meaning or a unit fails here.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{firetwin, ok, repo_path};
use firetwin::scenario::{reference, schema};

/// The file `written` holds what the repository holds at `committed`.
fn assert_committed(committed: &str, written: &Path, regenerate: &str) {
    let written = std::fs::read_to_string(written).unwrap();
    let held = std::fs::read_to_string(repo_path(committed)).unwrap_or_default();
    if written != held {
        let differ: Vec<String> = held
            .lines()
            .zip(written.lines())
            .filter(|(a, b)| a != b)
            .take(5)
            .map(|(a, b)| format!("committed: {a}\nbinary:    {b}"))
            .collect();
        panic!(
            "{committed} differs from what the binary writes ({} lines committed, {} written); \
             regenerate it with `{regenerate}`:\n{}",
            held.lines().count(),
            written.lines().count(),
            differ.join("\n")
        );
    }
}

#[test]
fn the_committed_scenario_key_reference_is_what_the_binary_writes() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("scenario-keys.md");
    ok(&firetwin(&[
        "reference",
        "scenario",
        "--markdown",
        page.to_str().unwrap(),
    ]));
    assert_committed(
        reference::REFERENCE_FILE,
        &page,
        "firetwin reference scenario --markdown docs/scenario-keys.md",
    );
}

#[test]
fn the_committed_schema_is_what_the_binary_writes() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("scenario.schema.json");
    ok(&firetwin(&[
        "reference",
        "schema",
        "--out",
        file.to_str().unwrap(),
    ]));
    assert_committed(
        schema::SCHEMA_FILE,
        &file,
        "firetwin reference schema --out schema/scenario.schema.json",
    );
}

#[test]
fn the_committed_man_pages_are_what_the_binary_writes() {
    let dir = tempfile::tempdir().unwrap();
    ok(&firetwin(&[
        "reference",
        "man",
        "--out-dir",
        dir.path().to_str().unwrap(),
    ]));
    let names = |d: &Path| -> BTreeSet<String> {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    };
    let written = names(dir.path());
    let regenerate = "firetwin reference man --out-dir docs/man";
    assert_eq!(
        written,
        names(&repo_path("docs/man")),
        "docs/man holds other pages than the binary writes; regenerate with `{regenerate}`"
    );
    for name in &written {
        assert_committed(
            &format!("docs/man/{name}"),
            &dir.path().join(name),
            regenerate,
        );
    }
}

/// Every key of the scenario types has a meaning (its doc comment) and, when it is a number,
/// a unit: a key added without them fails here, naming it.
#[test]
fn every_scenario_key_has_a_meaning_and_every_number_a_unit() {
    let tables = reference::tables(&schema::scenario_schema());
    let keys = tables.iter().map(|t| t.keys.len()).sum::<usize>();
    assert!(keys > 150, "only {keys} keys found");
    let gaps = reference::gaps(&tables);
    assert!(gaps.is_empty(), "{}", gaps.join("\n"));
}

/// The check above catches a field added without a doc comment or a unit: a type with one of
/// each (and one that has both) is judged as the scenario's are.
#[test]
fn a_key_without_a_doc_comment_or_unit_is_named() {
    #[allow(dead_code)]
    #[derive(schemars::JsonSchema)]
    struct Probe {
        /// A length (m).
        documented_m: f64,
        undocumented_m: f64,
        /// A number whose name says no unit.
        no_unit: f64,
    }
    let probe = schemars::schema_for!(Probe).to_value();
    let gaps = reference::gaps(&reference::tables(&probe));
    assert_eq!(gaps.len(), 2, "{gaps:#?}");
    assert!(
        gaps[0].starts_with("no_unit: a number without a unit"),
        "{gaps:#?}"
    );
    assert!(
        gaps[1].starts_with("undocumented_m: no meaning"),
        "{gaps:#?}"
    );
}

/// The dotted keys a TOML table sets, arrays of tables as `table.key`.
fn keys_set(prefix: &str, table: &toml::Table, out: &mut BTreeSet<String>) {
    for (name, value) in table {
        let key = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        match value {
            toml::Value::Table(t) => keys_set(&key, t, out),
            toml::Value::Array(items)
                if items.iter().all(toml::Value::is_table) && !items.is_empty() =>
            {
                for t in items.iter().filter_map(toml::Value::as_table) {
                    keys_set(&key, t, out);
                }
            }
            _ => {
                out.insert(key);
            }
        }
    }
}

fn shipped_scenarios() -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(repo_path("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.ends_with(".toml") && !name.ends_with(".expect.toml")
        })
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    files
}

/// Each key a shipped scenario sets has a row in the reference.
#[test]
fn every_key_the_shipped_scenarios_set_is_in_the_reference() {
    let listed: BTreeSet<String> = reference::tables(&schema::scenario_schema())
        .into_iter()
        .flat_map(|t| t.keys.into_iter().map(|e| e.key))
        .collect();
    for file in shipped_scenarios() {
        let table: toml::Table = toml::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let mut set = BTreeSet::new();
        keys_set("", &table, &mut set);
        let missing: Vec<_> = set.difference(&listed).collect();
        assert!(missing.is_empty(), "{}: {missing:?}", file.display());
    }
}

/// An independent JSON Schema validator (python-jsonschema) accepts every shipped scenario
/// against the committed schema, as an editor would, and refuses a misspelt key and a value
/// out of its range.
#[test]
fn the_shipped_scenarios_validate_against_the_schema() {
    let schema_file = repo_path(schema::SCHEMA_FILE);
    let script = repo_path("tests/reference/check_scenario_schema.py");
    let validate = |files: &[std::path::PathBuf]| {
        std::process::Command::new("python3")
            .arg(&script)
            .arg(&schema_file)
            .args(files)
            .output()
            .expect("python3 runs")
    };
    let out = validate(&shipped_scenarios());
    assert!(
        out.status.success(),
        "{}{}\n(pip install -r tests/requirements.txt)",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(repo_path("scenarios/class_20a.toml")).unwrap();
    let mut refused = Vec::new();
    for (name, text) in [
        (
            "misspelt.toml",
            good.replace("[chassis]", "[chassis]\nspeed_mp = 0.9"),
        ),
        ("gravity.toml", format!("gravity_mps2 = 98.1\n{good}")),
    ] {
        let file = dir.path().join(name);
        std::fs::write(&file, text).unwrap();
        refused.push(file);
    }
    let out = validate(&refused);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "{stdout}");
    assert!(stdout.contains("speed_mp"), "{stdout}");
    assert!(stdout.contains("gravity_mps2: 98.1"), "{stdout}");
}

/// Commands listed in the `Commands:` section of a `--help` text.
fn commands_in(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect()
}

/// Every command's help, nested ones included (`reference scenario`), ends with an example
/// of its use.
#[test]
fn every_command_s_help_shows_an_example() {
    let top = firetwin(&["--help"]);
    ok(&top);
    let mut todo: Vec<Vec<String>> = commands_in(&String::from_utf8_lossy(&top.stdout))
        .into_iter()
        .map(|c| vec![c])
        .collect();
    assert!(todo.len() >= 12, "{todo:?}");
    let mut seen = 0;
    while let Some(path) = todo.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let out = firetwin(&args);
        ok(&out);
        let help = String::from_utf8_lossy(&out.stdout);
        let example = help
            .lines()
            .skip_while(|l| !l.starts_with("Example"))
            .nth(1)
            .unwrap_or("");
        assert!(
            example.trim_start().starts_with("firetwin "),
            "`firetwin {}` shows no example:\n{help}",
            args.join(" ")
        );
        for sub in commands_in(&help) {
            let mut deeper = path.clone();
            deeper.push(sub);
            todo.push(deeper);
        }
        seen += 1;
    }
    assert!(seen >= 15, "{seen} commands");
}

#[test]
fn the_bash_completions_are_a_script_bash_accepts() {
    let out = firetwin(&["completions", "bash"]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("complete -F"));
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("firetwin.bash");
    std::fs::write(&script, &out.stdout).unwrap();
    let check = std::process::Command::new("bash")
        .arg("-n")
        .arg(&script)
        .output()
        .expect("bash runs");
    assert!(
        check.status.success(),
        "bash -n: {}",
        String::from_utf8_lossy(&check.stderr)
    );
}

/// zsh and fish get a script that completes every command (each shell's own syntax check
/// runs where that shell is installed).
#[test]
fn the_zsh_and_fish_completions_name_every_command() {
    let help = String::from_utf8_lossy(&firetwin(&["--help"]).stdout).into_owned();
    let commands = commands_in(&help);
    for (shell, marker) in [
        ("zsh", "#compdef firetwin"),
        ("fish", "complete -c firetwin"),
    ] {
        let out = firetwin(&["completions", shell]);
        ok(&out);
        let script = String::from_utf8_lossy(&out.stdout);
        assert!(script.contains(marker), "{shell}: {script}");
        for c in &commands {
            assert!(script.contains(c.as_str()), "{shell}: no `{c}`");
        }
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join(format!("firetwin.{shell}"));
        std::fs::write(&file, script.as_bytes()).unwrap();
        if let Ok(check) = std::process::Command::new(shell)
            .arg("-n")
            .arg(&file)
            .output()
        {
            assert!(
                check.status.success(),
                "{shell} -n: {}",
                String::from_utf8_lossy(&check.stderr)
            );
        }
    }
    assert_eq!(firetwin(&["completions", "tcsh"]).status.code(), Some(2));
}

/// The man page of firetwin names every command, each command has its own page, and `man`
/// renders them (where it is installed).
#[test]
fn the_man_pages_cover_every_command_and_render() {
    let dir = tempfile::tempdir().unwrap();
    ok(&firetwin(&[
        "reference",
        "man",
        "--out-dir",
        dir.path().to_str().unwrap(),
    ]));
    let help = String::from_utf8_lossy(&firetwin(&["--help"]).stdout).into_owned();
    let top = std::fs::read_to_string(dir.path().join("firetwin.1")).unwrap();
    for c in commands_in(&help) {
        assert!(
            top.contains(&format!("firetwin\\-{}", c.replace('-', "\\-"))),
            "{c}"
        );
        assert!(dir.path().join(format!("firetwin-{c}.1")).is_file(), "{c}");
    }
    let run_page = dir.path().join("firetwin-run.1");
    match std::process::Command::new("man")
        .arg("-l")
        .arg(&run_page)
        .env("MANPAGER", "cat")
        .env("MANWIDTH", "100")
        .output()
    {
        Ok(out) => {
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(text.contains("firetwin-run"), "{text}");
            assert!(text.contains("Example"), "{text}");
        }
        Err(e) => eprintln!("man not installed ({e}): the pages were not rendered"),
    }
}
