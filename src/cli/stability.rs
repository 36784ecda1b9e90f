//! `grainrig stability [--only TEXT] [--json] [--keep DIR]` — the stability matrix
//! ([`grainrig::scene::stability`]): small scenes on stiff and extreme cases, each run through
//! the scene layer and judged against a physical bound, printed as a table (case, step,
//! closure, result, verdict). Exits non-zero when a case does not give what it expects.

use grainrig::scene::stability;
use std::path::PathBuf;

/// Arguments of `grainrig stability`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run only the cases whose name contains this text (e.g. "drop", "Γ").
    #[arg(long)]
    pub only: Option<String>,
    /// Print the rows as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the scenes (and their bed checkpoints) here and keep them (default: a temporary
    /// directory, removed afterwards).
    #[arg(long)]
    pub keep: Option<PathBuf>,
}

/// Run `grainrig stability`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let (root, temporary) = match &a.keep {
        Some(d) => (d.clone(), false),
        None => (
            std::env::temp_dir().join(format!("grainrig-stability-{}", std::process::id())),
            true,
        ),
    };
    let cases: Vec<_> = stability::cases()
        .into_iter()
        .filter(|c| a.only.as_deref().is_none_or(|t| c.name.contains(t)))
        .collect();
    if cases.is_empty() {
        anyhow::bail!("--only: no case matches (see `grainrig stability` for the names)");
    }
    let mut rows = Vec::new();
    for (i, c) in cases.iter().enumerate() {
        let dir = root.join(format!("case-{i:02}"));
        grainrig::scene::options::check_dir_writable(&dir)?;
        let r = stability::row(c, &dir);
        if !a.json {
            eprintln!("{:>2}/{} {} — {}", i + 1, cases.len(), r.case, r.verdict);
        }
        rows.push(r);
    }
    if temporary {
        let _ = std::fs::remove_dir_all(&root);
    }
    let failed = rows.iter().filter(|r| !r.pass).count();
    let text = if a.json {
        let mut t = serde_json::to_string_pretty(&serde_json::json!({
            "cases": rows,
            "failed": failed,
        }))?;
        t.push('\n');
        t
    } else {
        format!(
            "stability matrix: {} cases, {} failed\n{}",
            rows.len(),
            failed,
            stability::table(&rows)
        )
    };
    grainrig::report::write_stdout(&text)
        .map_err(|e| anyhow::anyhow!("writing the table to standard output: {e}"))?;
    if failed > 0 {
        anyhow::bail!("{failed} stability case(s) did not give what they expect");
    }
    Ok(())
}
