//! `densify man [--dir DIR]` and `densify completions SHELL`: the man pages and shell
//! completions, generated from the clap definitions of the commands (clap_mangen,
//! clap_complete), so they cannot drift from the tool. Hidden from `--help`;
//! `scripts/install` installs their output.

use clap::CommandFactory;
use densify::mesh::io::write_atomic;
use densify::Result;
use std::path::PathBuf;

/// Arguments of `densify man`.
#[derive(clap::Args, Debug)]
pub struct ManArgs {
    /// Write `densify.1` and one `densify-COMMAND.1` per command into this folder
    /// (created if missing) instead of printing `densify.1`.
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
}

/// Arguments of `densify completions`.
#[derive(clap::Args, Debug)]
pub struct CompletionsArgs {
    /// bash, zsh, fish, elvish or powershell.
    pub shell: clap_complete::Shell,
}

/// The man page of `cmd` (roff).
fn render(cmd: clap::Command) -> Vec<u8> {
    let mut out = Vec::new();
    clap_mangen::Man::new(cmd)
        .render(&mut out)
        .expect("rendering into memory does not fail");
    out
}

/// Runs `densify man`.
pub fn man(args: ManArgs) -> Result<()> {
    let mut cmd = crate::Cli::command();
    cmd.build();
    let Some(dir) = args.dir else {
        use std::io::Write;
        let _ = std::io::stdout().write_all(&render(cmd));
        return Ok(());
    };
    std::fs::create_dir_all(&dir).map_err(|source| densify::Error::Io {
        path: dir.clone(),
        source,
    })?;
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        // `densify-lod(1)` documents `densify lod`.
        let name = format!("{}-{}", cmd.get_name(), sub.get_name());
        let page = sub
            .clone()
            .name(name.clone())
            .bin_name(format!("densify {}", sub.get_name()))
            .version(env!("CARGO_PKG_VERSION"));
        write_atomic(&dir.join(format!("{name}.1")), &render(page))?;
    }
    write_atomic(&dir.join("densify.1"), &render(cmd))?;
    Ok(())
}

/// Runs `densify completions`.
pub fn completions(args: CompletionsArgs) -> Result<()> {
    use std::io::Write;
    let mut cmd = crate::Cli::command();
    // Into memory first: the generator panics on a write error, and a closed pipe
    // (`densify completions bash | head`) is not an error.
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "densify", &mut script);
    let _ = std::io::stdout().write_all(&script);
    Ok(())
}
