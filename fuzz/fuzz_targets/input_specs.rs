//! Any text as a command-line input spec: the first byte picks the parser (steer, brake on the
//! default vehicle, manoeuvre setting, stability speeds); each answers with a value or an
//! error, never a panic, and a parsed steer input gives finite angles.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use roadtrain::vehicle::{presets, Combination};
use roadtrain_cli::spec;

fn ems() -> &'static Combination {
    static C: OnceLock<Combination> = OnceLock::new();
    C.get_or_init(|| presets::load(presets::DEFAULT).unwrap().unwrap())
}

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let text = String::from_utf8_lossy(rest);
    match pick % 3 {
        0 => {
            // `file:` reads a file: not a parser's input.
            if text.starts_with("file") {
                return;
            }
            if let Ok(s) = spec::steer(&text) {
                for k in 0..50 {
                    assert!(s.angle(f64::from(k) * 0.37).is_finite(), "{text}");
                }
                let _ = s.breakpoints();
            }
        }
        1 => {
            let _ = spec::brake(&text, ems(), "--brake");
        }
        _ => {
            let _ = spec::key_value(&text);
        }
    }
});
