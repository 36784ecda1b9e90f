//! `grainrig bench [SCENE.toml …] [--threads 1,2] [--code wide,v3,portable] [--lanes on,off] [--repeats 5] [--duration S] [--set KEY=VALUE …]`
//!
//! The DEM speed table: each container scene's first operating point, shaken from its
//! settled bed through the rig exactly as `grainrig run` shakes it, `--repeats` times on
//! each thread count (the thread counts alternate within each repeat, so a load that comes
//! and goes on a shared machine falls on all of them alike). Per scene and thread count:
//! particles, steps, wall seconds of the shaking phase (median, min–max), particle-steps
//! per second, the process's peak resident memory and the world's own heap per particle,
//! and the physical result (dissipated power, ledger closure) with whether it has the same
//! bits as on the first thread count, so speed is never bought with a different answer.
//! `--code` compares the engine's instruction-set copies ([`grainrig::dem::isa`]) the
//! same way, alternating with the thread counts, and `--lanes on,off` the pair loop's
//! touching contacts computed [`grainrig::contact::lanes::LANES`] at a time against one at a time
//! ([`grainrig::dem::engine::World::set_lanes`]).

use grainrig::dem::packing;
use grainrig::rig::container::{self, run::run_point, Lid, PointOptions};
use std::path::PathBuf;

/// Arguments of `grainrig bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Container scene files (default: rigs/container-vertical-50hz.toml, the 200-sphere
    /// main scene).
    pub scenes: Vec<PathBuf>,
    /// Thread counts to compare, comma-separated (capped at the machine's cores).
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Which copy of the engine's hot loops to time, comma-separated: `wide` (the widest the
    /// CPU runs: x86-64-v4 with AVX-512, or v3 with AVX2/FMA; the default), `v3` (x86-64-v3
    /// even where v4 runs) and/or `portable` (baseline x86-64).
    #[arg(long, value_delimiter = ',', default_value = "wide")]
    pub code: Vec<Code>,
    /// Whether the pair loop computes touching contacts sixteen at a time (`on`, the default,
    /// where the contact law has a lane formula) or one at a time (`off`); comma-separated
    /// to compare both (the same bits).
    #[arg(long, value_delimiter = ',', default_value = "on")]
    pub lanes: Vec<OnOff>,
    /// Repeats per scene and thread count (the median is reported; at least 1).
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Override the shaking duration, s (the scene's own by default).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Override a scene key before running (as `grainrig run --set`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// A switch a bench row runs with.
#[derive(Debug, Clone, Copy, PartialEq, clap::ValueEnum)]
pub enum OnOff {
    /// On.
    On,
    /// Off.
    Off,
}

/// The engine's instruction-set copy a bench row runs ([`grainrig::dem::isa`]).
#[derive(Debug, Clone, Copy, PartialEq, clap::ValueEnum)]
pub enum Code {
    /// The widest copy the CPU runs (the portable one if none, and the row says so).
    Wide,
    /// x86-64-v3 where the CPU runs it.
    V3,
    /// Baseline x86-64.
    Portable,
}

impl Code {
    /// The engine's copy this runs on this CPU.
    fn resolve(self) -> grainrig::dem::isa::Code {
        use grainrig::dem::isa::{widest, Code as C};
        match self {
            Code::Wide => widest(),
            Code::V3 => C::V3.min(widest()),
            Code::Portable => C::Portable,
        }
    }
}

/// One table row.
struct Row {
    scene: String,
    particles: usize,
    steps: u64,
    threads: usize,
    code: String,
    wall_s: Vec<f64>,
    cpu_s: Vec<f64>,
    power_w: f64,
    closure: f64,
    same_bits: bool,
}

/// Run `grainrig bench`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let scenes = if a.scenes.is_empty() {
        vec![PathBuf::from("rigs/container-vertical-50hz.toml")]
    } else {
        a.scenes.clone()
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut threads: Vec<usize> = a.threads.iter().map(|&t| t.clamp(1, cores)).collect();
    threads.dedup();
    let mut codes = a.code.clone();
    codes.dedup();
    let code_name = |c: Code| match (c, c.resolve()) {
        (Code::Portable, _) => "portable",
        (_, grainrig::dem::isa::Code::Portable) => "portable (no wider copy on this CPU)",
        (_, code) => code.name(),
    };
    let mut lanes = a.lanes.clone();
    lanes.dedup();
    // Every (thread count, code, lanes) combination, alternated within each repeat.
    let variants: Vec<(usize, Code, OnOff)> = threads
        .iter()
        .flat_map(|&t| codes.iter().map(move |&c| (t, c)))
        .flat_map(|(t, c)| lanes.iter().map(move |&l| (t, c, l)))
        .collect();
    if a.threads.iter().any(|&t| t > cores) {
        eprintln!("note: thread counts above this machine's {cores} cores were capped to {cores}");
    }
    let repeats = a.repeats.max(1);
    let mut rows = Vec::new();
    let mut heap = Vec::new();
    // One bar over every timed run (the runs' own shaking bars stay hidden inside it).
    let mut bar = grainrig::progress::Progress::new(
        "bench",
        (scenes.len() * repeats * variants.len()) as u64,
        "runs",
    );
    for path in &scenes {
        let mut doc = grainrig::scene::SceneDoc::read(path)?;
        for kv in &a.set {
            let Some((k, v)) = kv.split_once('=') else {
                anyhow::bail!("--set {kv}: expected KEY=VALUE (e.g. particles.count=2000)");
            };
            doc.set(k.trim(), v.trim())?;
        }
        if let Some(d) = a.duration {
            doc.set_f64("shaking.duration_s", d)?;
        }
        let s = grainrig::scene::container::load(&doc)?;
        let t0 = std::time::Instant::now();
        let prep = container::prepare(&s)?;
        eprintln!(
            "{}: bed {} ({}, {:.2} s)",
            path.display(),
            prep.bed_file.display(),
            if prep.regenerated {
                "packed now"
            } else {
                "checkpoint"
            },
            t0.elapsed().as_secs_f64()
        );
        let point = container::spec::points(&s)
            .into_iter()
            .next()
            .ok_or_else(|| anyhow::anyhow!("{}: no operating point", path.display()))?;
        // The world's own memory, in the box the runs use.
        let lid_z = matches!(s.box_.lid, Lid::Lowered).then_some(prep.bed.bed_top_m);
        let walls = packing::box_walls(s.box_.inner_size_m, lid_z);
        // Under the scene's own contact law (a Prony contact's memory is its arms).
        let laws = match &s.contact_law {
            Some(spec) => container::contact_law::laws_at(
                spec,
                &prep.bed.spec.pp,
                &prep.bed.spec.pw,
                s.contact_model.normal_tension,
                point.frequency_hz,
                container::species::second_friction(&s),
            )?,
            None => None,
        };
        let bed = &prep.bed;
        let (bytes, n) = match laws {
            None => {
                let w = bed.world(walls, Vec::new(), s.time_step_s)?;
                (w.heap_bytes(), w.len())
            }
            Some((container::contact_law::Laws::HertzMindlin(a, b), _)) => {
                let w = bed.world_with(a, b, walls, Vec::new(), s.time_step_s)?;
                (w.heap_bytes(), w.len())
            }
            Some((container::contact_law::Laws::PronyHertz(l), _)) => {
                let w = bed.world_with(l.0, l.1, walls, Vec::new(), s.time_step_s)?;
                (w.heap_bytes(), w.len())
            }
            Some((container::contact_law::Laws::MixedHertz(l), _)) => {
                let w = bed.world_with(l.0, l.1, walls, Vec::new(), s.time_step_s)?;
                (w.heap_bytes(), w.len())
            }
            Some((container::contact_law::Laws::MixedProny(l), _)) => {
                let w = bed.world_with(l.0, l.1, walls, Vec::new(), s.time_step_s)?;
                (w.heap_bytes(), w.len())
            }
        };
        heap.push((doc.stem(), bytes, n));
        let first = rows.len();
        for &(t, c, l) in &variants {
            rows.push(Row {
                scene: doc.stem(),
                particles: prep.bed.positions.len(),
                steps: 0,
                threads: t,
                code: match l {
                    OnOff::On => code_name(c).to_string(),
                    OnOff::Off => format!("{}, one contact at a time", code_name(c)),
                },
                wall_s: Vec::new(),
                cpu_s: Vec::new(),
                power_w: f64::NAN,
                closure: f64::NAN,
                same_bits: true,
            });
        }
        let mut reference = None;
        for _ in 0..repeats {
            for (k, &(t, c, l)) in variants.iter().enumerate() {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
                let c0 = cpu_seconds();
                let opts = PointOptions {
                    code: Some(c.resolve()),
                    one_at_a_time: l == OnOff::Off,
                    ..PointOptions::default()
                };
                let r = pool.install(|| run_point(&s, &prep, &point, &opts))?;
                let cpu = cpu_seconds() - c0;
                bar.inc(1);
                let row = &mut rows[first + k];
                let n = row.particles as f64;
                row.steps = r.steps;
                row.wall_s.push(r.steps as f64 * n / r.particle_steps_per_s);
                row.cpu_s.push(cpu);
                row.power_w = r.power_w;
                row.closure = r.ledger_closure_rel_error;
                let key = (serde_json::to_string(&r.ledger)?, r.power_w.to_bits());
                match &reference {
                    None => reference = Some(key),
                    Some(k0) => row.same_bits &= *k0 == key,
                }
            }
        }
    }
    bar.finish();
    let peak = peak_rss_bytes();
    println!("| scene | particles | steps | threads | code | wall s median (min–max) | particle-steps/s | CPU s median | particle-steps per CPU-s | peak RSS MB | world bytes/particle | power W | closure | same bits as first |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let mut w = r.wall_s.clone();
        w.sort_by(f64::total_cmp);
        let med = w[w.len() / 2];
        let (lo, hi) = (w[0], w[w.len() - 1]);
        let mut c = r.cpu_s.clone();
        c.sort_by(f64::total_cmp);
        let cmed = c[c.len() / 2];
        let bpp = heap
            .iter()
            .find(|h| h.0 == r.scene)
            .map_or(f64::NAN, |h| h.1 as f64 / h.2.max(1) as f64);
        println!(
            "| {} | {} | {} | {} | {} | {:.3} ({:.3}–{:.3}) | {:.3e} | {:.2} | {:.3e} | {} | {:.0} | {:.6} | {:.2e} | {} |",
            r.scene,
            r.particles,
            r.steps,
            r.threads,
            r.code,
            med,
            lo,
            hi,
            r.steps as f64 * r.particles as f64 / med,
            cmed,
            r.steps as f64 * r.particles as f64 / cmed,
            peak.map_or("n/a".to_string(), |b| format!("{:.1}", b as f64 / 1e6)),
            bpp,
            r.power_w,
            r.closure,
            if r.same_bits { "yes" } else { "NO" }
        );
    }
    println!(
        "(wall s: the shaking phase only, median of {repeats}; thread counts (and codes) alternate within each repeat; \
         code: the instruction set of the engine's hot loops (same bits in every copy), and whether the pair loop \
         computed its touching contacts one at a time instead of sixteen at a time (same bits); \
         CPU s: this process's user + system time over the whole point (shaking, the rig's calibration run and \
         the analysis; all threads), which stays meaningful on a loaded machine for one thread; \
         peak RSS: this whole process (VmHWM); world bytes/particle: the DEM world's own heap)"
    );
    Ok(())
}

/// User + system CPU seconds of this process (Linux /proc/self/stat, ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |k: usize| {
        f.get(k)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (tick(11) + tick(12)) / 100.0
}

/// Peak resident memory of this process (Linux VmHWM), bytes.
fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
