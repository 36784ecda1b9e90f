//! `grainrig analyse power|loop|energy TRACE …`

/// Arguments of `grainrig analyse`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grainrig analyse`.
pub fn run(_a: Args) -> anyhow::Result<()> {
    anyhow::bail!("`analyse` is not built yet (issue 2)")
}
