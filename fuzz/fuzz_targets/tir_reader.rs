//! Any text as a `.tir` file: the reader answers with a tyre or an error, never a panic; an
//! accepted tyre gives finite forces at its nominal load over a sweep of slips.
#![no_main]

use libfuzzer_sys::fuzz_target;
use roadtrain::tyre::{MagicFormula, SlipState, TyreModel};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(mf) = MagicFormula::from_tir(&text) {
        let fz = mf.c.FNOMIN;
        for k in -4..=4 {
            let s = f64::from(k) * 0.1;
            let slip = SlipState {
                vx: 20.0,
                slip_ratio: s,
                tan_slip_angle: s,
            };
            let f = mf.forces(&slip, fz, 1.0);
            assert!(
                f.longitudinal.is_finite() && f.lateral.is_finite(),
                "slip {s}"
            );
        }
    }
});
