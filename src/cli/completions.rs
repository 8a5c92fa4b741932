//! `firetwin completions bash|zsh|fish`: a shell completion script from this command line's
//! clap definitions (`clap_complete`), on stdout.

use clap::CommandFactory;
use clap_complete::Shell;

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shell the script is for
    #[arg(value_enum)]
    pub shell: ShellName,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ShellName {
    Bash,
    Zsh,
    Fish,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let shell = match args.shell {
        ShellName::Bash => Shell::Bash,
        ShellName::Zsh => Shell::Zsh,
        ShellName::Fish => Shell::Fish,
    };
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut super::Cli::command(), "firetwin", &mut script);
    super::emit(&String::from_utf8_lossy(&script))
}
