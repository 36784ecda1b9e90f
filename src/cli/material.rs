//! `grainrig material master|fit|query|kv …`

/// Arguments of `grainrig material`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grainrig material`.
pub fn run(_a: Args) -> anyhow::Result<()> {
    anyhow::bail!("`material` is not built yet (issue 3)")
}
