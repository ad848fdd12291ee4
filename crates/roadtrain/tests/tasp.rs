//! Tracking ability on a straight path (docs/validation.md, TASP): the swept width's
//! closed-form limit on a smooth level road, its mirror symmetry, and its convergence with the
//! integration step and the test length.

use rayon::prelude::*;
use roadtrain::manoeuvre::{self, tasp::tasp_window};
use roadtrain::measure::StraightPathWidth;
use roadtrain::sim::{simulate, Method};
use roadtrain::vehicle::{presets, Combination};

/// TASP of `c` with the manoeuvre's parameters `sets`, on its rough road unless `smooth`,
/// with `method` if given.
fn tasp(
    c: &Combination,
    sets: &[(&str, f64)],
    smooth: bool,
    method: Option<Method>,
) -> StraightPathWidth {
    let m = manoeuvre::find("tasp").unwrap();
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let v = m.values(&sets).unwrap();
    let mut run = m.prepare(c, &v).unwrap();
    if smooth {
        run.inputs.road.roughness = None;
    }
    if let Some(method) = method {
        run.settings.method = method;
    }
    let t = simulate(c, &run.inputs, &run.settings);
    assert_eq!(t.stop.to_string(), "reached the end time", "{}", c.name);
    roadtrain::measure::tasp(c, &run.inputs, &t, tasp_window(&v)).unwrap()
}

/// The widest point of the outline across the units: body half-widths and the outer tyre
/// edges at rest \[m\].
fn half_width(c: &Combination) -> f64 {
    let bodies = c.units.iter().map(|u| u.body.half_width);
    let tyres = c
        .wheels
        .iter()
        .map(|w| w.pivot[1].abs() + w.lateral_offset.abs() + c.axle_of(w).wheel.width / 2.0);
    bodies.chain(tyres).fold(0.0, f64::max)
}

/// On a smooth level road the vehicle runs straight: it sweeps its own width, and the steer
/// axle stays on the line.
#[test]
fn a_smooth_level_road_sweeps_the_vehicles_own_width() {
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let w = tasp(
        &c,
        &[("cross_slope_pct", 0.0), ("length_m", 300.0)],
        true,
        None,
    );
    let want = 2.0 * half_width(&c);
    assert!((w.width - want).abs() < 1e-3, "{} vs {want}", w.width);
    assert!(w.steer_axle_error < 1e-4, "{}", w.steer_axle_error);
}

/// A road falling to the left instead of the right mirrors the swept envelope (the EMS is
/// left–right symmetric).
#[test]
fn the_cross_slope_mirrors_the_envelope() {
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let [a, b]: [StraightPathWidth; 2] = [3.0, -3.0].map(|q| {
        tasp(
            &c,
            &[("cross_slope_pct", q), ("length_m", 300.0)],
            true,
            None,
        )
    });
    assert!(
        (a.left + b.right).abs() < 1e-6 && (a.right + b.left).abs() < 1e-6,
        "{a:?} {b:?}"
    );
    // The cross-slope alone moves the trailers downhill: wider than the vehicle.
    assert!(a.width > 2.0 * half_width(&c) + 0.05, "{a:?}");
}

/// The swept width converges with the step (a tenth of the tolerance, a fifth of the largest
/// step) and with the test length (the 1 500 m window adds less than 500 m did to 500 m).
#[test]
fn the_swept_width_converges_with_the_step_and_the_test_length() {
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let fine = Method::DormandPrince {
        rtol: 1e-7,
        atol: 1e-9,
        h_max: 0.01,
    };
    let cases: Vec<(f64, Option<Method>)> = vec![
        (1000.0, None),
        (1000.0, Some(fine)),
        (500.0, None),
        (1500.0, None),
    ];
    let w: Vec<StraightPathWidth> = cases
        .par_iter()
        .map(|(l, m)| tasp(&c, &[("length_m", *l)], false, *m))
        .collect();
    let [w1000, fine, w500, w1500] = [w[0], w[1], w[2], w[3]];
    println!(
        "TASP {:.4} m, fine steps {:.4} m; 500 / 1000 / 1500 m: {:.4} / {:.4} / {:.4} m",
        w1000.width, fine.width, w500.width, w1000.width, w1500.width
    );
    assert!(
        (w1000.width - fine.width).abs() < 2e-3,
        "{w1000:?} vs {fine:?}"
    );
    assert!(w500.width <= w1000.width && w1000.width <= w1500.width);
    assert!(w1500.width - w1000.width <= w1000.width - w500.width);
    assert!(w1500.width - w1000.width < 0.02, "{w1000:?} vs {w1500:?}");
    // The house driver holds the steer axle within about 20 mm of the line.
    assert!(w1000.steer_axle_error < 0.025, "{w1000:?}");
}
