//! The road stated as a friction (docs/vehicle-format.md, "Road friction"): every tyre of every
//! shipped preset realises the road's peak friction at its static load, in both directions,
//! on the dry road and on snow; the realised peak is the maximum of the whole slip curve, not
//! the Magic Formula's D; the removed key is refused with what replaced it; a tyre file whose
//! own grip is far from the road is warned about.

use roadtrain::tyre::curve::realised;
use roadtrain::tyre::inspect::{axle_tyres, inspect};
use roadtrain::tyre::{MagicFormula, TyreModel};
use roadtrain::vehicle::{from_toml, presets};

const TIR: &str = include_str!("../../../presets/tyres/335_65R22_5_G275MSA_95psi.tir");

#[test]
fn every_preset_tyre_realises_the_road_at_its_static_load_in_both_directions() {
    // Ghandriz et al.'s single-track tyres are linear in pure slip (their friction only
    // shares the longitudinal force out of the side force): they have no peak to realise.
    for p in presets::PRESETS
        .iter()
        .filter(|p| p.name != "ghandriz-a-double")
    {
        let c = presets::load(p.name).unwrap().unwrap();
        for mu in [0.8, 0.35, 1.0] {
            for r in inspect(&c, mu).iter().filter(|r| r.load_case == "static") {
                let (x, y) = (r.realised.peak_mu_x, r.realised.peak_mu_y);
                let want = mu;
                assert!(
                    (x / want - 1.0).abs() < 0.01 && (y / want - 1.0).abs() < 0.01,
                    "{} {} on μ {mu}: realises μx {x:.4}, μy {y:.4}",
                    p.name,
                    r.axle_name
                );
            }
        }
    }
}

#[test]
fn the_realised_peak_is_the_curves_maximum_not_its_peak_factor() {
    let mf = MagicFormula::from_tir(TIR).unwrap();
    let fz = mf.c.FNOMIN;
    let (dx, dy) = mf.peak_factors(fz);
    let r = realised(&mf, fz, 1.0);
    // C_y = 0.548 < 1: the lateral curve rises towards D_y·sin(C_y·π/2) at 90° and never
    // reaches D_y; C_x = 1.4 > 1: the longitudinal curve peaks at D_x inside the slip range.
    let asymptote = dy * libm::sin(mf.c.PCY1 * std::f64::consts::FRAC_PI_2);
    assert!(
        (r.peak_mu_y / asymptote - 1.0).abs() < 0.01,
        "μy {} against D sin(Cπ/2) = {asymptote}",
        r.peak_mu_y
    );
    assert!(r.peak_mu_y < 0.8 * dy);
    assert!(
        (r.peak_mu_x / dx - 1.0).abs() < 0.01,
        "μx {} against D_x {dx}",
        r.peak_mu_x
    );
    assert!(r.mu_y_10deg < r.mu_y_30deg && r.mu_y_30deg < r.peak_mu_y);
    assert!(r.sliding_mu_x < r.peak_mu_x);
    // The hot path's table agrees with the scan between its loads (within 0.5 %).
    for load in [0.3, 0.77, 1.13, 1.9] {
        let fz = load * mf.c.FNOMIN;
        let scan = realised(&mf, fz, 1.0);
        let (tx, ty) = mf.peak_friction(fz);
        assert!(
            (tx / scan.peak_mu_x - 1.0).abs() < 5e-3 && (ty / scan.peak_mu_y - 1.0).abs() < 5e-3,
            "at {load} × FNOMIN: table ({tx}, {ty}), scan ({}, {})",
            scan.peak_mu_x,
            scan.peak_mu_y
        );
    }
}

#[test]
fn a_tyres_friction_coefficient_is_what_it_realises_and_the_road_scales_it() {
    let p = presets::find("tractor-semitrailer").unwrap();
    let text = p
        .toml
        .replacen(".tir\" }", ".tir\", friction_coefficient = 0.9 }", 1);
    let c = from_toml(&text, "grippy.toml").unwrap();
    let first = &axle_tyres(&c)[0];
    let r = realised(first.tyre, first.static_load, 0.5 / 0.8);
    assert!(
        (r.peak_mu_x / (0.9 * 0.5 / 0.8) - 1.0).abs() < 0.01,
        "{r:?}"
    );
    assert!(
        (r.peak_mu_y / (0.9 * 0.5 / 0.8) - 1.0).abs() < 0.01,
        "{r:?}"
    );
    // The stiffnesses are the file's, whatever the friction.
    let plain = presets::load("tractor-semitrailer").unwrap().unwrap();
    let base = &axle_tyres(&plain)[0];
    let load = base.static_load;
    assert_eq!(
        first.tyre.cornering_stiffness(load),
        base.tyre.cornering_stiffness(load)
    );
}

#[test]
fn the_removed_friction_scale_is_refused_with_what_replaced_it() {
    let p = presets::find("tractor-semitrailer").unwrap();
    let text = p
        .toml
        .replacen(".tir\" }", ".tir\", friction_scale = 0.714 }", 1);
    let e = from_toml(&text, "old.toml").unwrap_err().to_string();
    assert!(e.contains("old.toml"), "{e}");
    assert!(e.contains("friction_scale"), "{e}");
    assert!(e.contains("friction_coefficient"), "{e}");
}

#[test]
fn a_file_far_from_the_road_is_warned_about() {
    let p = presets::find("tractor-semitrailer").unwrap();
    let plain = presets::load("tractor-semitrailer").unwrap().unwrap();
    assert!(
        !plain
            .warnings
            .iter()
            .any(|w| w.to_string().contains("realises")),
        "{:?}",
        plain.warnings
    );
    let text = p
        .toml
        .replacen(".tir\" }", ".tir\", friction_coefficient = 0.35 }", 1);
    let c = from_toml(&text, "snowy.toml").unwrap();
    assert!(
        c.warnings
            .iter()
            .any(|w| w.to_string().contains("realises μ_x") && w.to_string().contains("0.35")),
        "{:?}",
        c.warnings
    );
}
