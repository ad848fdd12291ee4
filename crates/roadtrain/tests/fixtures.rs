//! Equations of motion against the sympy fixtures (tests/data/eom-fixtures.json):
//! M, bias, Q and ṡ to 1e-9 relative for the three seed states (through the `seed-fixture`
//! preset) and the N = 4 chain (built from the fixture's own layout); contact points and
//! contact velocities in the wheel frames; coupling forces; and the paper's printed
//! equations as a negative control.

use nalgebra::DMatrix;
use roadtrain::chain::{Chain, Motion, Pose, Vec2, MAX_DOF, MAX_UNITS};
use roadtrain::dynamics::{Dynamics, UnitLoad};
use roadtrain::forces::{contact_point, rotate_into, rotate_out, wheel_heading};
use roadtrain::vehicle::{presets, Side};
use serde_json::Value;

fn fixtures() -> Value {
    serde_json::from_str(include_str!("data/eom-fixtures.json")).unwrap()
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Relative error with a floor scale, so entries that should be 0 compare absolutely against
/// the size of the quantity.
fn assert_close(what: &str, got: &[f64], want: &[f64], rel: f64) {
    let worst = got
        .iter()
        .zip(want)
        .map(|(g, w)| {
            (g - w).abs()
                / w.abs()
                    .max(want.iter().fold(0.0f64, |m, v| m.max(v.abs())) * 1e-6)
        })
        .fold(0.0, f64::max);
    if worst > 1e-13 {
        eprintln!("{what}: max rel err {worst:.1e}");
    }
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let err = (g - w).abs() / w.abs().max(scale * 1e-6);
        assert!(
            err < rel,
            "{what}[{k}]: got {g}, want {w} (rel err {err:.2e})"
        );
    }
}

/// One wheel as the fixtures describe it.
struct FixtureWheel {
    name: String,
    unit: usize,
    pivot: Vec2,
    offset: f64,
}

/// Applies the fixture's wheel forces and returns per-unit loads plus the contact points
/// (unit frame) and contact velocities (wheel frame) per wheel name.
#[allow(clippy::type_complexity)]
fn apply_forces(
    wheels: &[FixtureWheel],
    case: &Value,
    pose: &Pose,
    motion: &Motion,
) -> ([UnitLoad; MAX_UNITS], Vec<(String, Vec2, Vec2)>) {
    let mut loads = [UnitLoad::default(); MAX_UNITS];
    let mut kin = Vec::new();
    for w in wheels {
        let delta = case["steer_rad"]
            .get(&w.name)
            .and_then(Value::as_f64)
            .unwrap_or(0.0);
        let f = case["wheel_forces"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["wheel"] == w.name.as_str())
            .unwrap();
        let (sd, cd) = libm::sincos(delta);
        let p = contact_point(w.pivot, w.offset, sd, cd);
        let rho = pose.point(w.unit, p);
        let heading = wheel_heading(pose, w.unit, sd, cd);
        let force = rotate_out(
            heading,
            [
                f["F_long_N"].as_f64().unwrap(),
                f["F_lat_N"].as_f64().unwrap(),
            ],
        );
        let l = &mut loads[w.unit];
        l.force[0] += force[0];
        l.force[1] += force[1];
        l.moment += rho[0] * force[1] - rho[1] * force[0];
        let v = rotate_into(heading, motion.point_velocity(pose, w.unit, rho));
        kin.push((w.name.clone(), p, v));
    }
    (loads, kin)
}

struct Evaluated {
    m: DMatrix<f64>,
    bias: Vec<f64>,
    q: Vec<f64>,
    sdot: Vec<f64>,
    kin: Vec<(String, Vec2, Vec2)>,
    coupling: [Vec2; MAX_UNITS],
    pose: Pose,
    energy: f64,
}

fn evaluate(
    dynamics: &mut Dynamics,
    wheels: &[FixtureWheel],
    case: &Value,
    phi: &[f64],
    s: &[f64],
) -> Evaluated {
    let n = dynamics.chain().n_dof();
    let mut pose = Pose::default();
    let mut motion = Motion::default();
    dynamics.chain().pose(phi, &mut pose);
    dynamics.chain().motion(&pose, s, &mut motion);
    let (loads, kin) = apply_forces(wheels, case, &pose, &motion);
    let mut block = [[0.0; MAX_DOF]; MAX_DOF];
    dynamics.mass_matrix(&pose, &mut block);
    let m = DMatrix::from_fn(n, n, |a, b| block[a][b]);
    let mut bias = vec![0.0; n];
    dynamics.bias(&pose, s, &motion, &mut bias);
    let mut q = vec![0.0; n];
    dynamics.generalised_forces(&pose, &loads, &mut q);
    let mut sdot = vec![0.0; n];
    dynamics
        .accelerations(&pose, s, &motion, &q, &mut sdot)
        .unwrap();
    let mut acc = [[0.0; 2]; MAX_UNITS];
    dynamics.com_accelerations(&pose, s, &sdot, &motion, &mut acc);
    let mut coupling = [[0.0; 2]; MAX_UNITS];
    dynamics.coupling_forces(&acc, &loads, &mut coupling);
    Evaluated {
        m,
        bias,
        q,
        sdot,
        kin,
        coupling,
        pose,
        energy: dynamics.kinetic_energy(&motion),
    }
}

fn check(label: &str, e: &Evaluated, expected: &Value) {
    let want_m: Vec<f64> = expected["M"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(vecf)
        .collect();
    let n = e.q.len();
    let got_m: Vec<f64> = (0..n)
        .flat_map(|a| (0..n).map(move |b| (a, b)))
        .map(|(a, b)| e.m[(a, b)])
        .collect();
    assert_close(&format!("{label} M"), &got_m, &want_m, 1e-9);
    assert_close(
        &format!("{label} bias"),
        &e.bias,
        &vecf(&expected["bias"]),
        1e-9,
    );
    assert_close(&format!("{label} Q"), &e.q, &vecf(&expected["Q"]), 1e-9);
    assert_close(
        &format!("{label} sdot"),
        &e.sdot,
        &vecf(&expected["sdot"]),
        1e-9,
    );
    let t = expected["kinetic_energy_J"].as_f64().unwrap();
    assert!(
        ((e.energy - t) / t).abs() < 1e-12,
        "{label} T {} vs {t}",
        e.energy
    );
    for (name, p, v) in &e.kin {
        let want_p = vecf(&expected["wheel_contact_points_unit_frame_m"][name]);
        let want_v = vecf(&expected["wheel_contact_velocity_wheel_frame_mps"][name]);
        assert_close(&format!("{label} contact {name}"), p, &want_p, 1e-9);
        assert_close(
            &format!("{label} contact velocity {name}"),
            v,
            &want_v,
            1e-9,
        );
    }
}

/// The seed preset's wheels under the fixture names (01, 01', …, 23').
fn seed_wheels() -> (Dynamics, Vec<FixtureWheel>) {
    let c = presets::load("seed-fixture").unwrap().unwrap();
    let wheels = c
        .wheels
        .iter()
        .map(|w| FixtureWheel {
            name: format!(
                "{}{}{}",
                w.unit,
                w.axle + 1,
                if w.side == Side::Right { "'" } else { "" }
            ),
            unit: w.unit,
            pivot: w.pivot,
            offset: w.lateral_offset,
        })
        .collect();
    (Dynamics::of(&c), wheels)
}

#[test]
fn seed_cases_match_the_fixtures() {
    let fx = fixtures();
    let (mut dynamics, wheels) = seed_wheels();
    for case in fx["cases"].as_array().unwrap() {
        let st = &case["state"];
        let g = |k: &str| st[k].as_f64().unwrap();
        let phi = [g("phi1"), g("phi2")];
        let s = [g("v0"), g("u0"), g("omega0"), g("phidot1"), g("phidot2")];
        let e = evaluate(&mut dynamics, &wheels, case, &phi, &s);
        let label = case["name"].as_str().unwrap();
        let ex = &case["expected"];
        check(label, &e, ex);

        // Positions of the centres of gravity and the hinges.
        let com = &ex["unit_CoM_positions_tractor_frame_m"];
        for (i, key) in ["C0", "C1", "C2"].iter().enumerate() {
            assert_close(
                &format!("{label} {key}"),
                &e.pose.com[i],
                &vecf(&com[key]),
                1e-12,
            );
        }
        let hinges = &ex["coupling_positions_tractor_frame_m"];
        assert_close(
            &format!("{label} S0"),
            &e.pose.hinge[1],
            &vecf(&hinges["S0"]),
            1e-12,
        );
        assert_close(
            &format!("{label} S1"),
            &e.pose.hinge[2],
            &vecf(&hinges["S1"]),
            1e-12,
        );

        // Coupling forces (docs/model.md, Equations of motion).
        let cf = &ex["coupling_forces"];
        assert_close(
            &format!("{label} Λ1"),
            &e.coupling[1],
            &vecf(&cf["S0_tractor_frame_N"]),
            1e-8,
        );
        assert_close(
            &format!("{label} Λ2"),
            &e.coupling[2],
            &vecf(&cf["S1_tractor_frame_N"]),
            1e-8,
        );

        // Negative control: the paper's printed equations give something else.
        for key in [
            "sdot_paper_eq8_and_eq9_as_printed",
            "sdot_paper_eq14_structure",
        ] {
            let wrong = vecf(&case["negative_controls"][key]);
            let diff = e
                .sdot
                .iter()
                .zip(&wrong)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(diff > 1e-3, "{label}: matches the erroneous {key}");
        }
    }
}

#[test]
fn four_unit_chain_matches_the_fixture() {
    let fx = fixtures();
    let case = &fx["extra_general_case"];
    let layout = case["layout"].as_array().unwrap();
    let xy = |v: &Value| {
        if v.is_null() {
            [0.0, 0.0]
        } else {
            let a = vecf(v);
            [a[0], a[1]]
        }
    };
    let front: Vec<Vec2> = layout
        .iter()
        .map(|u| xy(&u["front_coupling_xy_m"]))
        .collect();
    let rear: Vec<Vec2> = layout
        .iter()
        .map(|u| xy(&u["rear_coupling_xy_m"]))
        .collect();
    let mass: Vec<f64> = layout.iter().map(|u| u["m_kg"].as_f64().unwrap()).collect();
    let inertia: Vec<f64> = layout
        .iter()
        .map(|u| u["I_kgm2"].as_f64().unwrap())
        .collect();
    let mut dynamics = Dynamics::new(Chain::new(&front, &rear), &mass, &inertia);
    let mut wheels = Vec::new();
    for (i, u) in layout.iter().enumerate() {
        for w in u["wheels"].as_array().unwrap() {
            let side = w["side"].as_f64().unwrap();
            wheels.push(FixtureWheel {
                name: w["name"].as_str().unwrap().to_string(),
                unit: i,
                pivot: [w["x_m"].as_f64().unwrap(), w["y_m"].as_f64().unwrap()],
                offset: side * w["scrub_eps_m"].as_f64().unwrap(),
            });
        }
    }
    let st = &case["state"];
    let g = |k: &str| st[k].as_f64().unwrap();
    let phi = [g("phi1"), g("phi2"), g("phi3")];
    let s = [
        g("v0"),
        g("u0"),
        g("omega0"),
        g("phidot1"),
        g("phidot2"),
        g("phidot3"),
    ];
    let e = evaluate(&mut dynamics, &wheels, case, &phi, &s);
    check("N=4", &e, &case["expected"]);
    let cf = &case["expected"]["coupling_forces_tractor_frame_N"];
    for j in 1..4 {
        assert_close(
            &format!("N=4 Λ{j}"),
            &e.coupling[j],
            &vecf(&cf[format!("K{j}")]),
            1e-8,
        );
    }
}
