//! The scene parser on arbitrary text: parse, read back, override a key and load every kind
//! (deserialise and validate; nothing is run) — never a panic or a hang.
#![no_main]
use grainrig::scene::{self, SceneDoc};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // The first line (if any) is a `--set KEY=VALUE`; the rest is the scene.
    let text = String::from_utf8_lossy(data);
    let (set, body) = text.split_once('\n').unwrap_or(("", &text));
    let Ok(mut doc) = SceneDoc::from_text(Path::new("/nonexistent/fuzz.toml"), body) else {
        return;
    };
    let _ = doc.kind();
    if let Some((k, v)) = set.split_once('=') {
        let _ = doc.get(k);
        let _ = doc.line_of(k);
        let _ = doc.set(k, v);
    }
    let _ = doc.fingerprint();
    let _ = scene::container::load(&doc);
    let _ = scene::drop_test::load(&doc);
    let _ = scene::particle_rig::load(&doc);
    let _ = scene::sdof_slider::load(&doc);
    let _ = scene::lowamp::load(&doc);
});
