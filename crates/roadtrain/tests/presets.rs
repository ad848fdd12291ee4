//! The layout library: every preset validates, carries the static axle loads its header
//! documents, runs the whole assessment with only the events its layout explains, and the
//! presets rank by low-speed off-tracking as the sum-of-squares formula predicts.

use rayon::prelude::*;
use roadtrain::loads::GRAVITY;
use roadtrain::measure::assessment::{run_manoeuvres, Assessment, ManoeuvreRun, Outcome as Found};
use roadtrain::vehicle::{presets, Combination, Steering};

/// Events a preset's layout explains, as (manoeuvre, event kind): every other event fails the
/// test.
fn expected_events(preset: &str) -> &'static [(&'static str, &'static str)] {
    match preset {
        // A 6x2's single driven axle spins its inner wheel near the top of the steady-circle
        // ramp (docs/manoeuvres.md: the EMS does above 3.3 m/s²; this tractor's drive axle
        // carries 7.8 t).
        "tractor-semitrailer-6x2" => &[("steady-circle", "wheel spin")],
        // The same for the Nordic 6x2 truck, whose one driven axle carries 9.25 t.
        "nordic-truck-dolly-semitrailer" => &[("steady-circle", "wheel spin")],
        // The 12.5 m ring is far inside what a 28–32 m A-double can turn: its last hinge
        // folds past 90°.
        "a-double" => &[("eu-turning-circle", "jackknife")],
        // The source's own model: its linear side forces are not bounded, and at walking speed
        // the dolly's identified stiffnesses ask for more than μF_z (the event says so).
        "ghandriz-a-double" => &[
            ("eu-turning-circle", "jackknife"),
            ("eu-turning-circle", "tyre saturation"),
            ("pbs-low-speed-turn", "tyre saturation"),
        ],
        "ghandriz-a-double-two-track" => &[
            ("eu-turning-circle", "jackknife"),
            ("eu-turning-circle", "tyre saturation"),
            ("pbs-low-speed-turn", "tyre saturation"),
            ("steady-circle", "tyre saturation"),
        ],
        // Two tridems scrubbing on the ring (its rear tridem pivots almost on the spot), and
        // the tandem drive's inner wheels at the top of the steady-circle ramp (at their
        // friction, or spinning). Its rear hinge folds past 90° just after the ring's 360°.
        "b-double" => &[
            ("eu-turning-circle", "wheel spin"),
            ("eu-turning-circle", "jackknife"),
            ("steady-circle", "wheel spin"),
            ("steady-circle", "tyre saturation"),
        ],
        // At 100 km/h the house driver holding the steer axle on TASP's line and this
        // combination make an unstable loop (open loop its sway is damped, ζ = 0.20): the
        // trailer sways up and rolls over (docs/layouts.md).
        "truck-centre-axle-trailer" => &[("tasp", "wheel lift"), ("tasp", "rollover")],
        _ => &[],
    }
}

/// Layouts whose steer axle the path follower cannot keep within 30 mm of the PBS lane
/// change's path, even with the path corrected run by run: the truck-based ones with a
/// lightly damped driver–vehicle loop at 88 km/h (the Nordic truck sways at about 0.3 Hz from
/// the first run).
const DRIVER_CANNOT_HOLD: [&str; 1] = ["nordic-truck-dolly-semitrailer"];

/// Per manoeuvre: its name, how it ended, its events.
type Outcome = (&'static str, String, Vec<String>);

fn assess(c: &Combination) -> (Assessment, Vec<Outcome>) {
    let runs = run_manoeuvres(c).unwrap();
    let events = runs
        .iter()
        .map(|r| {
            (
                r.name,
                r.trajectory.stop.to_string(),
                r.trajectory.events.iter().map(|e| e.what.clone()).collect(),
            )
        })
        .collect();
    (Assessment::of_runs(c, &runs), events)
}

#[test]
fn every_preset_validates_with_its_documented_axle_loads() {
    for p in presets::PRESETS {
        let c = presets::load(p.name).unwrap().unwrap();
        let weight: f64 = c.wheels.iter().map(|w| w.static_load).sum();
        // Loads given in the file (a peer's own set) need only balance as the peer did: the
        // Ghandriz et al. loads sum to the weight at their g = 9.81 m/s², 0.035 % above ours.
        let given = c
            .spec
            .units
            .iter()
            .flat_map(|u| &u.axles)
            .all(|a| a.static_load_n.is_some());
        let tolerance = if given { 5e-4 * c.total_mass() } else { 1e-6 };
        assert!(
            (weight / GRAVITY - c.total_mass()).abs() < tolerance,
            "{}",
            p.name
        );
        if p.axle_loads_t.is_empty() {
            continue;
        }
        assert_eq!(p.axle_loads_t.len(), c.n_units(), "{}", p.name);
        for (u, want) in c.units.iter().zip(p.axle_loads_t) {
            let got: Vec<f64> = u
                .axles
                .iter()
                .map(|a| a.static_load / GRAVITY / 1000.0)
                .collect();
            assert_eq!(got.len(), want.len(), "{} {}", p.name, u.name);
            for (g, w) in got.iter().zip(*want) {
                assert!(
                    (g - w).abs() < 0.006,
                    "{} {}: {got:?} vs documented {want:?}",
                    p.name,
                    u.name
                );
            }
        }
    }
}

#[test]
fn every_preset_runs_the_assessment_with_only_the_events_its_layout_explains() {
    let failures: Vec<String> = presets::PRESETS
        .par_iter()
        .filter(|p| p.name != "seed-fixture")
        .flat_map(|p| {
            let c = presets::load(p.name).unwrap().unwrap();
            let (a, runs) = assess(&c);
            let allowed = expected_events(p.name);
            let mut bad = Vec::new();
            for (m, stop, events) in &runs {
                for e in events {
                    let kind = e.split(':').next().unwrap();
                    if !allowed.contains(&(*m, kind)) {
                        bad.push(format!("{}: {m}: unexpected event `{e}`", p.name));
                    }
                }
                let stop_kind = stop.split(':').next().unwrap();
                if stop != "reached the end time" && !allowed.contains(&(*m, stop_kind)) {
                    bad.push(format!("{}: {m} ended: {stop}", p.name));
                }
            }
            // Every measure is a number, and the ones every layout has are there — except the
            // lane change's where the path follower cannot keep this layout's steer axle
            // within the test's 30 mm of the path: those say so instead.
            let unheld = DRIVER_CANNOT_HOLD.contains(&p.name);
            for id in [
                "lssp",
                "tail_swing",
                "rearward_amplification",
                "hsto",
                "srt",
                "steer_axle_path_error",
            ] {
                let m = a.measures.iter().find(|m| m.id == id);
                let lane_change = matches!(id, "rearward_amplification" | "hsto");
                let ok = match m {
                    Some(m) if unheld && lane_change => {
                        m.value().is_none()
                            && m.note()
                                .is_some_and(|n| n.contains("missed the prescribed path"))
                    }
                    Some(m) => m.value().is_some(),
                    None => false,
                };
                if !ok {
                    bad.push(format!("{}: no {id}", p.name));
                }
            }
            let error = a.get("steer_axle_path_error").and_then(|m| m.value());
            if error.is_some_and(|e| (e > 0.030) != unheld) {
                bad.push(format!("{}: steer-axle path error {error:?} m", p.name));
            }
            bad
        })
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The sum-of-squares prediction of low-speed off-tracking's driver, D = Σ L_i² − Σ c_i²:
/// the last axle runs on √(R² − D) when the steer axle runs on R (docs/validation.md, closed form C1), with
/// L_i from each unit's steering point (steer axle, front coupling) to its effective rear
/// axle (the static-load-weighted centre of its fixed axles) and c_i from there to its rear
/// coupling.
fn sum_of_squares(c: &Combination) -> f64 {
    let mut d = 0.0;
    for (i, u) in c.units.iter().enumerate() {
        let fixed: Vec<_> = u
            .axles
            .iter()
            .filter(|a| a.steering == Steering::Fixed)
            .collect();
        let w: f64 = fixed.iter().map(|a| a.static_load).sum();
        let rear = fixed.iter().map(|a| a.static_load * a.x).sum::<f64>() / w;
        let front = if i == 0 {
            u.axles
                .iter()
                .find(|a| matches!(a.steering, Steering::Driver { .. }))
                .unwrap()
                .x
        } else {
            u.front_coupling.unwrap().x
        };
        d += (rear - front).powi(2);
        if let Some(k) = u.rear_coupling {
            d -= (k.x - rear).powi(2);
        }
    }
    d
}

#[test]
fn presets_rank_by_low_speed_offtracking_as_the_sum_of_squares_predicts() {
    // Fixed-axle layouts that complete the EU ring's 360° (command-steered axles are outside
    // the formula; the A-doubles fold up in the ring).
    let names = [
        "ems-truck-dolly-semitrailer",
        "tractor-semitrailer",
        "tractor-semitrailer-6x2",
        "b-double",
        "truck-centre-axle-trailer",
        "truck-full-trailer",
        "nordic-truck-dolly-semitrailer",
    ];
    let mut rows: Vec<(&str, f64, f64)> = names
        .par_iter()
        .map(|name| {
            let c = presets::load(name).unwrap().unwrap();
            // The prescribed 360° alone (the B-double folds in further turns).
            let m = roadtrain::manoeuvre::find("eu-turning-circle").unwrap();
            let run = m
                .prepare(&c, &m.values(&[("steady_turns".into(), 0.0)]).unwrap())
                .unwrap();
            let trajectory = roadtrain::sim::simulate(&c, &run.inputs, &run.settings);
            let ring = ManoeuvreRun {
                name: "eu-turning-circle",
                direction: 1.0,
                run,
                trajectory,
            };
            let a = Assessment::of_runs(&c, &[ring]);
            let ot = a
                .measures
                .iter()
                .find(|m| m.id == "low_speed_offtracking")
                .unwrap()
                .value()
                .unwrap();
            (*name, sum_of_squares(&c), ot)
        })
        .collect();
    rows.sort_by(|a, b| a.1.total_cmp(&b.1));
    for r in &rows {
        eprintln!(
            "{:<32} Σ L² − Σ c² = {:6.1} m²   off-tracking {:.2} m",
            r.0, r.1, r.2
        );
    }
    for w in rows.windows(2) {
        assert!(
            w[0].2 < w[1].2,
            "{} (D = {:.1} m²) off-tracks {:.2} m, not less than {} (D = {:.1} m²): {:.2} m",
            w[0].0,
            w[0].1,
            w[0].2,
            w[1].0,
            w[1].1,
            w[1].2
        );
    }
}

#[test]
fn the_doubles_fold_after_the_prescribed_ring_and_fail_it_on_measured_radii() {
    // Both fold a hinge past 90° after the prescribed 360°, in the further turns: the 360° was
    // covered, so its radii are measured and fail, and the steady state is a FAIL without a
    // value, naming the semitrailer whose hitch runs inside its wheelbase.
    for (name, unit) in [("a-double", "semitrailer2"), ("b-double", "semitrailer")] {
        let c = presets::load(name).unwrap().unwrap();
        let ring = ManoeuvreRun::new(&c, "eu-turning-circle").unwrap();
        assert!(ring.trajectory.stop.to_string().starts_with("jackknife"));
        let a = Assessment::of_runs(&c, &[ring]);
        for id in ["eu_ring_inner_radius", "eu_ring_annulus", "eu_tail_swing"] {
            let m = a.get(id).unwrap();
            assert!(m.value().is_some(), "{name} {id}: {:?}", m.outcome);
            assert!(m.how.contains("jackknife"), "{name} {id}: {}", m.how);
        }
        let inner = a.get("eu_ring_inner_radius").unwrap();
        assert!(inner.value().unwrap() < 5.3, "{name}: {:?}", inner.outcome);
        for id in ["eu_ring_inner_radius_steady", "eu_ring_outer_radius_steady"] {
            match &a.get(id).unwrap().outcome {
                Found::Failed { why } => assert!(
                    why.contains("no steady state") && why.contains(&format!("`{unit}`")),
                    "{name} {id}: {why}"
                ),
                o => panic!("{name} {id}: {o:?}"),
            }
            assert_eq!(a.get(id).unwrap().verdict().pass, Some(false));
        }
        assert!(a.complete());
    }
}
