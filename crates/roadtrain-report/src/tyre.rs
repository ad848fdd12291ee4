//! The tyre inspector's outputs (`roadtrain tyre`): the table for the terminal, the JSON, and
//! with `--out` the curves as CSV and SVG.

use crate::output::Sink;
use crate::svg::{self, Series};
use anyhow::Result;
use roadtrain::tyre::inspect::{curves, Curves, TyreReport, CURVE_LOADS, ENVELOPE_ANGLES_DEG};
use std::fmt::Write as _;

const COLOURS: [&str; 5] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"];

/// The reports as a table for the terminal.
pub fn table(reports: &[TyreReport]) -> String {
    let mut out = String::new();
    if let Some(r) = reports.first() {
        match r.road_friction {
            Some(mu) => writeln!(out, "on a road of friction {mu:.2}:").unwrap(),
            None => writeln!(out, "on the file's own test surface:").unwrap(),
        }
    }
    out.push_str(
        "axle               load    load [N]  μx peak  κ at peak  μx locked  μy peak  α at peak [°]  μy 10°  μy 30°  C_α [kN/rad]  C_κ [kN]  σ_α [m]  σ_κ [m]\n",
    );
    for r in reports {
        let name = if r.axle_name.is_empty() {
            "file"
        } else {
            &r.axle_name
        };
        let sigma = |s: Option<f64>| s.map_or("-".into(), |s| format!("{s:.2}"));
        let case = match (r.load_case, r.load_factor) {
            ("scaled", Some(k)) => format!("{k:.2}×st"),
            (case, _) => case.to_string(),
        };
        writeln!(
            out,
            "{name:<18} {case:<7} {:>8.0}  {:>7.3}  {:>9.3}  {:>9.3}  {:>7.3}  {:>13.1}  {:>6.3}  {:>6.3}  {:>12.1}  {:>8.1}  {:>7}  {:>7}",
            r.load_n,
            r.realised.peak_mu_x,
            r.realised.slip_at_peak_x,
            r.realised.sliding_mu_x,
            r.realised.peak_mu_y,
            r.realised.slip_angle_at_peak_y_rad.to_degrees(),
            r.realised.mu_y_10deg,
            r.realised.mu_y_30deg,
            r.cornering_stiffness_n_rad / 1e3,
            r.longitudinal_stiffness_n / 1e3,
            sigma(r.relaxation_length_lateral_m),
            sigma(r.relaxation_length_longitudinal_m),
        )
        .unwrap();
    }
    out
}

/// The reports as JSON: a list of objects, one per axle and load case.
pub fn json(reports: &[TyreReport]) -> Result<String> {
    Ok(serde_json::to_string_pretty(reports)?)
}

/// One tyre to draw: its name (`truck_a1`, or `file`), the curves, and the load they are about.
pub struct Drawn {
    /// File-name prefix and title.
    pub name: String,
    /// The load the curves are about \[N\].
    pub load: f64,
    /// The curves.
    pub curves: Curves,
}

/// The curves of one tyre model about `load` on friction scale `scale`, named `name`.
pub fn drawn<M: roadtrain::tyre::TyreModel>(name: &str, tyre: &M, load: f64, scale: f64) -> Drawn {
    Drawn {
        name: name.to_string(),
        load,
        curves: curves(tyre, load, scale),
    }
}

fn pure_csv(x_header: &str, y: &str, rows: &[(f64, [f64; 3])], load: f64) -> String {
    let mut s = x_header.to_string();
    for r in CURVE_LOADS {
        write!(s, ",{y}_at_{:.0}_n", r * load).unwrap();
    }
    s.push('\n');
    for (x, v) in rows {
        writeln!(s, "{x},{},{},{}", v[0], v[1], v[2]).unwrap();
    }
    s
}

fn pure_svg(
    title: &str,
    x: &str,
    y: &str,
    rows: &[(f64, [f64; 3])],
    load: f64,
    scale_y: f64,
) -> String {
    let series: Vec<Series> = CURVE_LOADS
        .iter()
        .enumerate()
        .map(|(k, r)| Series {
            name: format!("F_z = {:.1} kN ({r} × static)", r * load / 1e3),
            points: rows.iter().map(|(x, v)| (*x, v[k] * scale_y)).collect(),
            colour: COLOURS[k],
        })
        .collect();
    svg::line_chart(title, x, y, &series)
}

/// Writes the curves of each drawn tyre into `out`: `NAME-fx.csv` (F_x(κ)), `NAME-fy.csv`
/// (F_y(α)), `NAME-mz.csv` (M_z(α)) at 0.5, 1 and 1.5 × the load, `NAME-combined.csv` (the
/// combined-slip envelope), and an SVG of each.
pub fn write(drawn: &[Drawn], out: &dyn Sink) -> Result<()> {
    for d in drawn {
        let c = &d.curves;
        let n = &d.name;
        let file = |ext: &str| format!("{n}-{ext}");
        out.text(
            &file("fx.csv"),
            &pure_csv("slip_ratio_-", "fx_n", &c.fx, d.load),
        )?;
        out.text(
            &file("fy.csv"),
            &pure_csv("slip_angle_deg", "fy_n", &c.fy, d.load),
        )?;
        out.text(
            &file("mz.csv"),
            &pure_csv("slip_angle_deg", "mz_n_m", &c.mz, d.load),
        )?;
        let mut env = String::from("slip_angle_deg,slip_ratio_-,fx_n,fy_n\n");
        for (a, curve) in ENVELOPE_ANGLES_DEG.iter().zip(&c.envelope) {
            for (k, fx, fy) in curve {
                writeln!(env, "{a},{k},{fx},{fy}").unwrap();
            }
        }
        out.text(&file("combined.csv"), &env)?;
        out.text(
            &file("fx.svg"),
            &pure_svg(
                &format!("{n}: longitudinal force, pure slip"),
                "slip ratio κ [-]",
                "F_x [kN]",
                &c.fx,
                d.load,
                1e-3,
            ),
        )?;
        out.text(
            &file("fy.svg"),
            &pure_svg(
                &format!("{n}: lateral force, pure slip"),
                "slip angle α [°]",
                "F_y [kN]",
                &c.fy,
                d.load,
                1e-3,
            ),
        )?;
        out.text(
            &file("mz.svg"),
            &pure_svg(
                &format!("{n}: aligning moment, pure slip"),
                "slip angle α [°]",
                "M_z [N·m]",
                &c.mz,
                d.load,
                1.0,
            ),
        )?;
        let series: Vec<Series> = ENVELOPE_ANGLES_DEG
            .iter()
            .zip(&c.envelope)
            .enumerate()
            .map(|(k, (a, curve))| Series {
                name: format!("α = {a}°, κ from −1 to 1"),
                points: curve
                    .iter()
                    .map(|(_, fx, fy)| (fx / 1e3, fy / 1e3))
                    .collect(),
                colour: COLOURS[k % COLOURS.len()],
            })
            .collect();
        out.text(
            &file("combined.svg"),
            &svg::line_chart(
                &format!("{n}: combined slip at F_z = {:.1} kN", d.load / 1e3),
                "F_x [kN]",
                "F_y [kN]",
                &series,
            ),
        )?;
    }
    Ok(())
}
