//! Any text as a `--vary` spec against the default vehicle file: the spec parses or is refused;
//! a parsed key is checked against the file (suggestions on a miss) and its first value set
//! into the file's text, which then loads or is refused — never a panic; grids never wrap.
#![no_main]

use libfuzzer_sys::fuzz_target;
use roadtrain::sweep::{cases, check_keys, Vary};
use roadtrain::vehicle::{edit, from_toml, presets};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let src = presets::find(presets::DEFAULT).unwrap().toml;
    let tyres = |f: &str| {
        presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| format!("no shipped tyre file `{f}`"))
    };
    let vary: Vec<Vary> = text
        .split('\n')
        .take(4)
        .filter_map(|s| Vary::parse(s).ok())
        .collect();
    if vary.is_empty() {
        return;
    }
    let _ = cases(&vary);
    if check_keys(src, "ems.toml", &tyres, &vary).is_ok() {
        for v in &vary {
            let _ = edit::get_number(src, &v.key);
            if let Ok((edited, _)) = edit::set_number(src, &v.key, v.values[0]) {
                let _ = from_toml(&edited, "ems.toml");
            }
        }
    }
});
