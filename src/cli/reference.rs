//! `firetwin reference scenario|schema|man`: the references generated from the code. The
//! scenario-key table and the JSON Schema come from the scenario types
//! ([`firetwin::scenario::reference`], [`firetwin::scenario::schema`]); the man pages from
//! this command line's clap definitions (`clap_mangen`). The committed copies
//! (`docs/scenario-keys.md`, `schema/scenario.schema.json`, `docs/man/`) are checked against
//! these by `tests/reference_docs.rs`.

use std::path::{Path, PathBuf};

use clap::CommandFactory;

use super::CliError;
use firetwin::scenario::{reference, schema};

#[derive(Debug, clap::Subcommand)]
pub enum Reference {
    /// Every scenario key with its type, default, unit, range and meaning, as Markdown.
    #[command(
        after_help = "Example:\n  firetwin reference scenario --markdown docs/scenario-keys.md"
    )]
    Scenario {
        /// Write the Markdown here (else it goes to stdout)
        #[arg(long, value_name = "FILE")]
        markdown: Option<PathBuf>,
    },
    /// The scenario file's JSON Schema, for editors (Taplo, Even Better TOML).
    #[command(
        after_help = "Example:\n  firetwin reference schema --out schema/scenario.schema.json"
    )]
    Schema {
        /// Write the schema here (else it goes to stdout)
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// A man page for firetwin and one for each of its commands (`firetwin-run.1`, …).
    #[command(
        after_help = "Example:\n  firetwin reference man --out-dir docs/man\n  man -l docs/man/firetwin-run.1"
    )]
    Man {
        /// The folder the pages are written to
        #[arg(long, value_name = "DIR")]
        out_dir: PathBuf,
    },
}

pub fn run(which: &Reference) -> Result<(), CliError> {
    match which {
        Reference::Scenario { markdown } => {
            let tables = reference::tables(&schema::scenario_schema());
            let gaps = reference::gaps(&tables);
            if !gaps.is_empty() {
                return Err(CliError::BadArgument {
                    flag: "reference scenario",
                    problem: format!(
                        "the scenario types leave keys undocumented:\n  {}",
                        gaps.join("\n  ")
                    ),
                });
            }
            write_or_print(
                "--markdown",
                markdown.as_deref(),
                &reference::to_markdown(&tables),
            )
        }
        Reference::Schema { out } => {
            write_or_print("--out", out.as_deref(), &schema::scenario_schema_text())
        }
        Reference::Man { out_dir } => {
            if !out_dir.is_dir() {
                return Err(CliError::BadArgument {
                    flag: "--out-dir",
                    problem: format!("the folder {} does not exist", out_dir.display()),
                });
            }
            let pages = man_pages();
            let paths: Vec<PathBuf> = pages.iter().map(|(name, _)| out_dir.join(name)).collect();
            let files: Vec<(&Path, &str)> = paths
                .iter()
                .zip(&pages)
                .map(|(path, (_, text))| (path.as_path(), text.as_str()))
                .collect();
            super::write_all_atomically(&files)
        }
    }
}

fn write_or_print(flag: &'static str, file: Option<&Path>, text: &str) -> Result<(), CliError> {
    match file {
        Some(file) => {
            if let Some(dir) = super::missing_dir(file) {
                return Err(CliError::BadArgument {
                    flag,
                    problem: format!("the folder {} does not exist", dir.display()),
                });
            }
            super::write_all_atomically(&[(file, text)])
        }
        None => super::emit(text),
    }
}

/// The man pages of `firetwin` and of every command under it, as (file name, roff text).
fn man_pages() -> Vec<(String, String)> {
    let mut cmd = super::Cli::command().disable_help_subcommand(true);
    cmd.build();
    let mut pages = Vec::new();
    collect_pages(&cmd, &mut pages);
    pages
}

fn collect_pages(cmd: &clap::Command, pages: &mut Vec<(String, String)>) {
    let man = clap_mangen::Man::new(cmd.clone());
    let mut text = Vec::new();
    man.render(&mut text)
        .expect("rendering into memory cannot fail");
    pages.push((
        man.get_filename(),
        String::from_utf8(text).expect("roff text is UTF-8"),
    ));
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        collect_pages(sub, pages);
    }
}
