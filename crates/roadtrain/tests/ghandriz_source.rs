//! The `ghandriz-a-double` preset is the single-track model of Ghandriz et al. (2020) as
//! their code sets it up; its default case (30 km/h, steer 0.2 rad·sin(2πt/20), 60 s) is
//! reproduced against `data/ghandriz-source-smooth.csv`, the same model written down
//! independently (Kane's method, `tools/ghandriz_source_model.py`) and integrated at a
//! tolerance of 1e-12. Measured: positions within 1e-9 m, headings and articulation angles
//! within 6e-9 rad, yaw rates within 3e-7 rad/s (docs/validation.md).

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::trajectory::StopReason;
use roadtrain::vehicle::presets;

const REFERENCE: &str = include_str!("data/ghandriz-source-smooth.csv");

#[test]
fn the_source_case_is_reproduced() {
    let c = presets::load("ghandriz-a-double").unwrap().unwrap();
    let speed = 30.0 / 3.6;
    let inputs = Inputs::new(
        SteerInput::Sine {
            amplitude: 0.2,
            frequency: 0.05,
            start: 0.0,
        },
        SpeedControl::Hold { target: speed },
        speed,
    );
    let mut settings = Settings::new(60.0);
    settings.output_interval = 0.5;
    let tr = simulate(&c, &inputs, &settings);
    assert_eq!(tr.stop, StopReason::EndTime);
    let mut lines = REFERENCE.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), tr.samples);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // (reference column, roadtrain column, tolerance): the articulation angles share the
    // source's sign (the unit ahead's yaw minus the next one's).
    let mut pairs = vec![
        ("x_m", "unit0_x_m".to_string(), 1e-6),
        ("y_m", "unit0_y_m".to_string(), 1e-6),
        ("vx_m_s", "unit0_vx_m_s".to_string(), 1e-6),
        ("vy_m_s", "unit0_vy_m_s".to_string(), 1e-6),
    ];
    let names: Vec<(String, String, String)> = (0..4)
        .map(|i| {
            (
                format!("yaw{i}_rad"),
                format!("yaw_rate{i}_rad_s"),
                format!("{i}"),
            )
        })
        .collect();
    for (yaw, rate, i) in &names {
        pairs.push((yaw.as_str(), format!("unit{i}_heading_rad"), 1e-7));
        pairs.push((rate.as_str(), format!("unit{i}_yaw_rate_rad_s"), 1e-6));
    }
    let arts: Vec<String> = (1..4).map(|j| format!("articulation{j}_rad")).collect();
    for (j, a) in arts.iter().enumerate() {
        pairs.push((a.as_str(), format!("phi{}_rad", j + 1), 1e-7));
    }
    let t = tr.get("t_s");
    for (reference, ours, tol) in pairs {
        let k = col(reference);
        let values = tr.get(&ours);
        let worst = rows
            .iter()
            .zip(values)
            .map(|(r, v)| (r[k] - v).abs())
            .fold(0.0f64, f64::max);
        assert!(
            worst < tol,
            "{ours}: differs from {reference} by {worst:e} (tolerance {tol:e})"
        );
    }
    for (r, tk) in rows.iter().zip(t) {
        assert!((r[0] - tk).abs() < 1e-9);
    }
    // The case is not trivial: the trailers swing by 0.25–0.33 rad and the yaw rates reach
    // 0.31–0.34 rad/s.
    let peak = |name: &str| tr.get(name).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak("phi2_rad") > 0.3 && peak("unit3_yaw_rate_rad_s") > 0.3);
}
