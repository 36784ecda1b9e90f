//! The bed-checkpoint reader on arbitrary bytes (seed it with a real checkpoint, see
//! `fuzz/Cargo.toml`): parse, check against its own spec and against the thesis's, and when
//! a checkpoint passes, build its world and take a few steps — never a panic or a hang
//! (a corrupt cache must re-pack, not crash a run).
#![no_main]
use grainrig::dem::motion::AtRest;
use grainrig::dem::packing::{box_walls, escape_planes, Bed, PackingSpec};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(bed) = serde_json::from_slice::<Bed>(data) else {
        return;
    };
    let _ = bed.check(&PackingSpec::thesis(bed.spec.count.min(400), 1));
    if bed.check(&bed.spec).is_err() || bed.spec.count > 400 {
        return;
    }
    let walls = box_walls(bed.spec.inner_size_m, None);
    let escape = escape_planes(&walls, Some(bed.spec.inner_size_m[2] * 10.0 + 1.0));
    if let Ok(mut w) = bed.world(walls, escape, None) {
        let _ = w.run_prescribed(&AtRest, 20);
    }
});
