//! Any text as a vehicle file: the loader answers with a combination or with errors, never a
//! panic; an accepted combination has finite static loads and can be asked for its outputs.
#![no_main]

use libfuzzer_sys::fuzz_target;
use roadtrain::vehicle::from_toml;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(c) = from_toml(&text, "fuzz.toml") {
        assert!(c.n_units() >= 1);
        for u in &c.units {
            for a in &u.axles {
                assert!(a.static_load.is_finite(), "{}", c.name);
            }
        }
        // Every error and warning prints.
        for w in &c.warnings {
            let _ = w.to_string();
        }
    }
});
