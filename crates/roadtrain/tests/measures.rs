//! Each measure on a constructed trajectory whose answer is known in closed form.

use std::f64::consts::{FRAC_PI_2, PI};

use roadtrain::driver::Path;
use roadtrain::measure::{self, Geometry, PlacedPath};
use roadtrain::trajectory::{Column, StopReason, Trajectory};
use roadtrain::vehicle::{from_toml, presets, Combination};

/// A rigid two-axle truck: body 0 … 8 m, CoG at 4 m, axles at 1 m (steered) and 6 m, width
/// 2.5 m, tyre centres at ±1.0 m, tyres 0.3 m wide.
fn truck() -> Combination {
    from_toml(
        r#"
name = "box"
[[units]]
name = "truck"
mass_kg = 10000.0
yaw_inertia_kg_m2 = 50000.0
cog_x_m = 4.0
cog_height_m = 1.0
body = { length_m = 8.0, width_m = 2.5 }
[[units.axles]]
x_m = 1.0
half_track_m = 1.0
steering = "driver"
ackermann = false
tyre = { model = "linear", cornering_stiffness_n_per_rad = 2e5, width_m = 0.3 }
[[units.axles]]
x_m = 6.0
half_track_m = 1.0
driven = true
tyre = { model = "linear", cornering_stiffness_n_per_rad = 2e5, width_m = 0.3 }
"#,
        "box.toml",
    )
    .unwrap()
}

/// A trajectory of the given columns.
fn trajectory(columns: Vec<(&str, Vec<f64>)>) -> Trajectory {
    let n = columns.first().map_or(0, |c| c.1.len());
    Trajectory {
        columns: columns
            .into_iter()
            .map(|(name, values)| Column {
                name: name.to_string(),
                unit: "-",
                values,
            })
            .collect(),
        stop: StopReason::EndTime,
        samples: n,
        stop_time: 0.0,
        events: Vec::new(),
        n_rhs: 0,
        n_steps: 0,
    }
}

/// Unit 0 of `c` with its CoG at `pos(k)` and heading `heading(k)`, wheels unsteered.
fn poses(
    c: &Combination,
    n: usize,
    pos: impl Fn(usize) -> [f64; 2],
    heading: impl Fn(usize) -> f64,
) -> Trajectory {
    let mut cols = vec![
        ("t_s", (0..n).map(|k| k as f64 * 0.1).collect()),
        ("unit0_x_m", (0..n).map(|k| pos(k)[0]).collect()),
        ("unit0_y_m", (0..n).map(|k| pos(k)[1]).collect()),
        ("unit0_heading_rad", (0..n).map(&heading).collect()),
    ];
    let names: Vec<String> = c
        .wheels
        .iter()
        .map(|w| format!("wheel_{}_steer_rad", w.name))
        .collect();
    let leaked: Vec<&'static str> = names
        .into_iter()
        .map(|s| &*Box::leak(s.into_boxed_str()))
        .collect();
    for name in leaked {
        cols.push((name, vec![0.0; n]));
    }
    trajectory(cols)
}

#[test]
fn yaw_damping_of_a_damped_sinusoid() {
    for zeta in [0.05, 0.15, 0.3] {
        let wn = 2.0 * PI * 0.5;
        let wd = wn * (1.0f64 - zeta * zeta).sqrt();
        let time: Vec<f64> = (0..4000).map(|k| k as f64 * 0.005).collect();
        let phi: Vec<f64> = time
            .iter()
            .map(|&t| 0.1 * libm::exp(-zeta * wn * t) * libm::sin(wd * t))
            .collect();
        let peaks = measure::peaks_after(&time, &phi, 0.0, 0.05);
        let z = measure::yaw_damping_of(&peaks).unwrap();
        assert!((z - zeta).abs() < 0.005, "ζ {zeta}: measured {z}");
        let t = trajectory(vec![("t_s", time.clone()), ("phi1_rad", phi)]);
        let y = measure::yaw_damping(&t, 2, 0.0).unwrap();
        assert_eq!(y, measure::Damping::Ratio(z));
    }
}

#[test]
fn a_vehicle_on_a_circle_sweeps_the_width_of_its_geometry() {
    // The truck's CoG on a circle of radius 15 m about (0, 15), heading tangent: every point
    // (x, y) of the unit runs on radius √((15 − y)² + x²).
    let c = truck();
    let r0: f64 = 15.0;
    let n = 200;
    let theta = |k: usize| 0.3 + 1.2 * k as f64 / n as f64;
    let t = poses(
        &c,
        n,
        |k| [r0 * libm::sin(theta(k)), r0 - r0 * libm::cos(theta(k))],
        theta,
    );
    let g = Geometry::new(&c, &t);
    // Reference path: the circle of radius 16.5 m about the same centre, from the bottom.
    let mut b = Path::builder(0.0, -1.5, 0.0);
    b.arc(16.5, 2.0 * FRAC_PI_2);
    let path = b.build();
    let placed = PlacedPath {
        path: &path,
        origin: [0.0, 0.0],
    };
    let s = measure::swept_path(&g, &placed, 1.0);
    // Tyres: x = ±3 (front 1 m from the body front → +3 from the CoG; rear −2), y = ±(1 ± 0.15).
    let radius = |x: f64, y: f64| libm::hypot(r0 - y, x);
    let outer = [radius(3.0, -1.15), radius(-2.0, -1.15)]
        .into_iter()
        .fold(0.0, f64::max);
    let inner = [radius(3.0, 1.15), radius(-2.0, 1.15)]
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert!(
        (s.width - (outer - inner)).abs() < 1e-6,
        "{} vs {}",
        s.width,
        outer - inner
    );
    // The dimension line's ends are the widest section's: as long as the width, radial.
    let [a, b] = s.width_ends;
    assert!((libm::hypot(a[0] - b[0], a[1] - b[1]) - s.width).abs() < 1e-6);
    let ra = libm::hypot(a[0], a[1] - r0);
    let rb = libm::hypot(b[0], b[1] - r0);
    assert!(
        (ra - outer).abs() < 1e-6 && (rb - inner).abs() < 1e-6,
        "{ra} {rb}"
    );
}

#[test]
fn frontal_and_tail_swing_of_known_motions() {
    let c = truck();
    // Frontal swing on a circle: the rear axle (2 m behind the CoG) on radius ρ = 10 m,
    // heading tangent there; the outer front corner (4 m ahead of the CoG, 6 m ahead of the
    // axle, 1.25 m out) runs on √((ρ + 1.25)² + 6²); against a path of radius 12 m the swing
    // is that minus 12.
    let rho: f64 = 10.0;
    let n = 100;
    let theta = |k: usize| 0.5 + 0.5 * k as f64 / n as f64;
    let axle = |k: usize| [rho * libm::sin(theta(k)), rho - rho * libm::cos(theta(k))];
    let t = poses(
        &c,
        n,
        |k| {
            let a = axle(k);
            [
                a[0] + 2.0 * libm::cos(theta(k)),
                a[1] + 2.0 * libm::sin(theta(k)),
            ]
        },
        theta,
    );
    let g = Geometry::new(&c, &t);
    let mut b = Path::builder(0.0, -2.0, 0.0);
    b.arc(12.0, 2.0 * FRAC_PI_2);
    let path = b.build();
    let fs = measure::frontal_swing(
        &g,
        &PlacedPath {
            path: &path,
            origin: [0.0, 0.0],
        },
        1.0,
    );
    let expected = libm::hypot(rho + 1.25, 6.0) - 12.0;
    assert!(
        (fs.prime_mover - expected).abs() < 1e-6,
        "{} vs {expected}",
        fs.prime_mover
    );
    assert_eq!(fs.mod_, None);
    // Its dimension line runs from the path (R 12 m) out to the corner.
    let [foot, corner] = fs.prime_mover_at;
    let r = |p: [f64; 2]| libm::hypot(p[0], p[1] - rho);
    assert!((r(foot) - 12.0).abs() < 1e-6 && (r(corner) - 12.0 - expected).abs() < 1e-6);
    // Tail swing of a pure rotation about the rear axle centre (CoG 2 m ahead of it): the rear
    // outer corner, 2 m behind the axle and 1.25 m out, swings out by √(2² + 1.25²) − 1.25.
    let n = 400;
    let th = |k: usize| FRAC_PI_2 * k as f64 / n as f64;
    let pivot = [0.0, 0.0];
    let t = poses(
        &c,
        n,
        |k| {
            [
                pivot[0] + 2.0 * libm::cos(th(k)),
                pivot[1] + 2.0 * libm::sin(th(k)),
            ]
        },
        th,
    );
    let ts = measure::tail_swing(&Geometry::new(&c, &t), 1.0);
    let expected = libm::hypot(2.0f64, 1.25) - 1.25;
    assert!((ts[0] - expected).abs() < 1e-4, "{} vs {expected}", ts[0]);
    // Where: the corner beyond the initial outer side line y = −1.25, the foot on that line.
    let e = measure::tail_swing_at(&Geometry::new(&c, &t), 1.0)[0];
    let [foot, corner] = e.at;
    assert_eq!(e.value, ts[0]);
    assert!((foot[1] + 1.25).abs() < 1e-12 && foot[0] == corner[0]);
    assert!((foot[1] - corner[1] - e.value).abs() < 1e-12);
}

#[test]
fn rearward_amplification_and_hsto_of_known_signals() {
    let c = presets::load("tractor-semitrailer").unwrap().unwrap();
    let n = 1000;
    let time: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
    let w = 2.0 * PI * 0.4;
    let a_steer: Vec<f64> = time
        .iter()
        .map(|&t| 1.47 * libm::sin(w * t) * (t < 2.5) as i32 as f64)
        .collect();
    let a_last: Vec<f64> = time
        .iter()
        .map(|&t| 1.8 * 1.47 * libm::sin(w * (t - 0.4)) * ((0.4..2.9).contains(&t)) as i32 as f64)
        .collect();
    // The last unit's CoG: heading 0, lateral position rising to 1.464 + 0.3 m (at X ≈ 4.3 m,
    // where the steer axle ran at 1.464 m) then settling.
    let y_last: Vec<f64> = time
        .iter()
        .map(|&t| 1.464 + 0.3 * libm::exp(-(t - 8.0f64).powi(2)))
        .collect();
    let mut cols = vec![
        ("t_s", time.clone()),
        ("steer_axle_ay_m_s2", a_steer),
        ("unit1_ay_m_s2", a_last),
        (
            "unit0_yaw_rate_rad_s",
            time.iter().map(|&t| 0.1 * libm::sin(w * t)).collect(),
        ),
        (
            "unit1_yaw_rate_rad_s",
            time.iter().map(|&t| 0.13 * libm::sin(w * t)).collect(),
        ),
        ("steer_axle_y_m", vec![1.464; n]),
        ("steer_axle_x_m", time.iter().map(|t| t + 3.0).collect()),
        ("unit1_y_m", y_last),
    ];
    for i in 0..2 {
        if i == 0 {
            cols.push(("unit0_x_m", time.clone()));
            cols.push(("unit0_y_m", vec![0.0; n]));
        } else {
            cols.push(("unit1_x_m", time.clone()));
        }
        cols.push((
            if i == 0 {
                "unit0_heading_rad"
            } else {
                "unit1_heading_rad"
            },
            vec![0.0; n],
        ));
    }
    let names: Vec<&'static str> = c
        .wheels
        .iter()
        .map(|w| &*Box::leak(format!("wheel_{}_steer_rad", w.name).into_boxed_str()))
        .collect();
    for name in names {
        cols.push((name, vec![0.0; n]));
    }
    let t = trajectory(cols);
    assert!((measure::rearward_amplification(&t, 2) - 1.8).abs() < 1e-3);
    assert!((measure::rearward_amplification_yaw(&t, 2) - 1.3).abs() < 1e-9);
    let h = measure::hsto(&Geometry::new(&c, &t), &t);
    assert!((h - 0.3).abs() < 1e-3, "HSTO {h}");
}

#[test]
fn srt_of_a_rigid_truck_is_the_roll_formula() {
    // As tests/force_model.rs: the rear axle's inner wheels lift at
    // a = (N t/2)/(K φ' + N z/g), φ' = m d/(ΣK − m g d).
    let c = presets::load("tractor-semitrailer").unwrap().unwrap();
    let (srt, first) = measure::static_rollover_threshold(&c).unwrap();
    assert_eq!(first, 0, "tractor and semitrailer roll together");
    assert!(srt > 0.25 * 9.81 && srt < 0.6 * 9.81, "SRT {srt}");
    let truck = truck();
    let (srt, _) = measure::static_rollover_threshold(&truck).unwrap();
    let g = 9.81;
    let u = &truck.units[0];
    let (n1, n2) = (u.axles[0].static_load, u.axles[1].static_load);
    let h_ra = (n1 * 0.7 + n2 * 0.7) / (n1 + n2);
    let d = 1.0 - h_ra;
    let per = 10000.0 * d / (2.0e6 - 10000.0 * g * d);
    let expected = (n2 * 2.0 / 2.0) / (1.0e6 * per + n2 * 0.7 / g);
    assert!((srt / expected - 1.0).abs() < 1e-9, "{srt} vs {expected}");
}

#[test]
fn gradients_fit_lines() {
    let x: Vec<f64> = (0..100).map(|k| k as f64 * 0.03).collect();
    let y: Vec<f64> = x.iter().map(|a| 0.012 * a + 0.05).collect();
    assert!((measure::gradient(&x, &y, 0.5, 2.5).unwrap() - 0.012).abs() < 1e-12);
    assert_eq!(measure::gradient(&x, &y, 10.0, 20.0), None);
}

#[test]
fn levels_grade_and_limits_judge() {
    use measure::levels::{LSSP, SRT};
    let v = LSSP.judge(8.0);
    assert_eq!((v.level, v.limit, v.pass), (Some(2), Some(8.7), Some(true)));
    let v = LSSP.judge(14.0);
    assert_eq!((v.level, v.pass), (None, Some(false)));
    assert_eq!(SRT.judge(0.4).pass, Some(true));
    assert_eq!(SRT.judge(0.3).pass, Some(false));
}

#[test]
fn ring_and_offtracking_of_a_unit_on_a_circle() {
    // The truck with its rear axle (2 m behind the CoG) on radius ρ = 8 m about (0, 8),
    // heading tangent there, all the way round. Its body spans x ∈ [−6, 2] about the axle
    // and |y| ≤ 1.25: nearest point to the centre ρ − 1.25 (the inner side abreast of the
    // axle), farthest the outer front corner √((ρ + 1.25)² + 6²).
    let c = truck();
    let rho: f64 = 8.0;
    let n = 720;
    let theta = |k: usize| 2.0 * PI * k as f64 / n as f64;
    let axle = |k: usize| [rho * libm::sin(theta(k)), rho - rho * libm::cos(theta(k))];
    let t = poses(
        &c,
        n,
        |k| {
            let a = axle(k);
            [
                a[0] + 2.0 * libm::cos(theta(k)),
                a[1] + 2.0 * libm::sin(theta(k)),
            ]
        },
        theta,
    );
    let g = Geometry::new(&c, &t);
    let centre = [0.0, rho];
    let outer_corner = libm::hypot(rho + 1.25, 6.0);
    let on = vec![true; n];
    // Guided on its own radius: nothing sticks out beyond the corner.
    let r = measure::eu_ring(&g, centre, -1.25, 1.0, &on, outer_corner);
    assert!(
        (r.inner_radius - (rho - 1.25)).abs() < 1e-9,
        "{}",
        r.inner_radius
    );
    assert!((r.outer_radius - outer_corner).abs() < 1e-9);
    // The nearest body point lies on the inner side, at the inner radius from the centre.
    let d = libm::hypot(r.inner_at[0] - centre[0], r.inner_at[1] - centre[1]);
    assert!((d - r.inner_radius).abs() < 1e-9, "{d}");
    assert!((r.annulus - (outer_corner - rho + 1.25)).abs() < 1e-9);
    // Off-tracking of a single unit: steer axle (5 m ahead of the axle) on √(ρ² + 5²).
    let o = measure::low_speed_offtracking(&g, n - 1, centre).unwrap();
    assert!((o - ((rho * rho + 25.0).sqrt() - rho)).abs() < 1e-9, "{o}");
}
