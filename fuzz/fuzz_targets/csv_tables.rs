//! Any text as a steer table or a waypoint file (the first byte picks which): a value or an
//! error, never a panic; an accepted path answers every station with finite points, NaN
//! included.
#![no_main]

use libfuzzer_sys::fuzz_target;
use roadtrain_cli::spec;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let text = String::from_utf8_lossy(rest);
    if pick % 2 == 0 {
        if let Ok(s) = spec::steer_table_from(&text, "steer.csv") {
            for k in -2..40 {
                assert!(s.angle(f64::from(k) * 0.25).is_finite());
            }
        }
    } else if let Ok(p) = spec::waypoints_from(&text, "path.csv") {
        let l = p.length();
        for s in [f64::NAN, -1.0, 0.0, 0.5 * l, l, l + 1.0] {
            let q = p.at(s);
            assert!(q.x.is_finite() && q.y.is_finite() && q.heading.is_finite(), "{s}");
            let _ = p.project(q.x + 0.3, q.y - 0.2, 0.0, 6.0);
        }
    }
});
