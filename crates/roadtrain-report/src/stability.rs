//! `roadtrain stability`: the linear picture of a vehicle — modes against speed, the
//! critical speed, rearward amplification against frequency, steady-state gains — written as
//! `eigenvalues.csv`, `frequency-response.csv`, `stability.json` and three SVG plots, and as
//! a section of the `assess` report.

use std::fmt::Write as _;

use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use roadtrain::linear;
use roadtrain::number::short;
use roadtrain::stability::{
    self, least_damped, linearise, steady_state, Complex, Linearisation, ModeShape, OperatingPoint,
    SteadyState,
};
use roadtrain::vehicle::Combination;
use serde_json::{json, Map, Value};

use crate::output;
use crate::svg::{self, esc, Series, COLOURS};

/// Chain participation below which a mode has no dominant joint in eigenvalues.csv.
const CHAIN_SHARE_NONE: f64 = 1e-6;

/// Speeds at which the least damping is reported (km/h): ISO 14791's 80, PBS's 88, and 100.
pub const REPORT_SPEEDS_KMH: [f64; 3] = [80.0, 88.0, 100.0];

/// Frequency range of the rearward-amplification scan \[Hz\].
const RWA_RANGE_HZ: (f64, f64) = (0.05, 3.0);

/// The modes at one speed.
pub struct AtSpeed {
    /// Speed \[km/h\].
    pub speed_kmh: f64,
    /// Every mode, one of each conjugate pair.
    pub modes: Vec<ModeShape>,
}

/// The whole study.
pub struct Study {
    /// Lateral acceleration of the steady turns analysed (0: straight running) \[m/s²\].
    pub lateral_acceleration: f64,
    /// Modes at each analysed speed.
    pub speeds: Vec<AtSpeed>,
    /// Least damping of the chain's oscillatory modes at [`REPORT_SPEEDS_KMH`].
    pub least_damping: Vec<(f64, Option<f64>)>,
    /// Critical speed of straight running within the analysed range \[km/h\].
    pub critical_speed_kmh: Option<f64>,
    /// ISO 14791's extrapolated zero-damping speed from the analysed speeds ≥ 80 km/h \[km/h\].
    pub extrapolated_kmh: Option<f64>,
    /// Speed of the frequency response \[km/h\].
    pub response_speed_kmh: f64,
    /// The linear model at that speed.
    pub response_model: Linearisation,
    /// Its frequency response at the report's frequencies (0.05–3 Hz, 151 logarithmic
    /// steps): (frequency \[Hz\], H of every output per radian of road-wheel angle), computed
    /// once for the CSV and the plots.
    pub response: Vec<(f64, Vec<Complex<f64>>)>,
    /// RWA(f) peak, CoG to CoG (last unit's over the first unit's): (frequency \[Hz\], value).
    pub rwa_peak: (f64, f64),
    /// RWA(f) peak referred to the steer axle, as the PBS test measures it (last unit's CoG
    /// over the steer axle): (frequency \[Hz\], value); `None` without a driver-steered axle.
    pub rwa_peak_steer_axle: Option<(f64, f64)>,
    /// Steady-state coefficients at the response speed.
    pub steady: SteadyState,
}

/// The speeds a study linearises at \[km/h\]: from walking pace to beyond any road train's.
pub const SPEEDS_KMH: (f64, f64) = (1.0, 250.0);
/// The largest |a_y| a study linearises about \[m/s²\]: 2 g, beyond any road's friction.
pub const MAX_AY: f64 = 20.0;

/// Checks a study's response speed \[km/h\] and lateral acceleration \[m/s²\] against
/// [`SPEEDS_KMH`] and [`MAX_AY`], naming them as `names` (the CLI's flags, Python's
/// arguments).
pub fn check_point(response_kmh: f64, ay: f64, names: (&str, &str)) -> Result<()> {
    let (lo, hi) = SPEEDS_KMH;
    if !(response_kmh.is_finite() && (lo..=hi).contains(&response_kmh)) {
        bail!(
            "{} = {}: must lie within {} … {} km/h",
            names.0,
            short(response_kmh),
            short(lo),
            short(hi)
        );
    }
    if !(ay.is_finite() && ay.abs() <= MAX_AY) {
        bail!(
            "{} = {}: must lie within -{MAX_AY} … {MAX_AY} m/s² (no road holds a steady turn beyond 2 g)",
            names.1,
            short(ay)
        );
    }
    Ok(())
}

/// Parses `FROM:TO:STEP` (km/h, inclusive) into the list of speeds.
pub fn parse_speeds(spec: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = spec.split(':').collect();
    let bad = || format!("--speeds `{spec}`: expected FROM:TO:STEP in km/h, e.g. 20:140:5");
    if parts.len() != 3 {
        bail!(bad());
    }
    let v: Vec<f64> = parts
        .iter()
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .with_context(bad)?;
    let (from, to, step) = (v[0], v[1], v[2]);
    let (lo, hi) = SPEEDS_KMH;
    if !(from >= lo && to >= from && to <= hi && step > 0.0 && step.is_finite()) {
        bail!("--speeds `{spec}`: needs {lo} ≤ FROM ≤ TO ≤ {hi} and STEP > 0 (km/h)");
    }
    // Counted in floating point: the count of a tiny step does not wrap.
    let count = ((to - from) / step + 1e-9).floor() + 1.0;
    if count > 1001.0 {
        bail!(
            "--speeds `{spec}`: {} speeds is too many (at most 1001)",
            roadtrain::number::short(count)
        );
    }
    let n = count as usize - 1;
    Ok((0..=n).map(|k| from + step * k as f64).collect())
}

fn modes_at(c: &Combination, kmh: f64, ay: f64) -> Result<Vec<ModeShape>> {
    let at = || {
        format!(
            "linearising at {} km/h, a_y = {} m/s²",
            short(kmh),
            short(ay)
        )
    };
    let lin = OperatingPoint::turn(c, kmh / 3.6, ay)
        .and_then(|p| linearise(c, p))
        .with_context(at)?;
    lin.modes()
        .with_context(|| format!("the modes at {kmh} km/h, a_y = {ay} m/s²"))
}

/// Runs the study about straight running (`ay` = 0) or steady turns at lateral acceleration
/// `ay` \[m/s²\]: modes at every speed of `speeds_kmh` (in parallel), the critical speed, the
/// least damping at the report speeds, and the frequency response at `response_kmh`; the
/// steady-state gains are those of straight running.
pub fn study(c: &Combination, speeds_kmh: &[f64], response_kmh: f64, ay: f64) -> Result<Study> {
    let speeds: Vec<AtSpeed> = speeds_kmh
        .par_iter()
        .map(|&kmh| {
            Ok(AtSpeed {
                speed_kmh: kmh,
                modes: modes_at(c, kmh, ay)?,
            })
        })
        .collect::<Result<_>>()?;
    let least_damping = REPORT_SPEEDS_KMH
        .par_iter()
        .map(|&kmh| {
            let least = |m: &[ModeShape]| least_damped(m).map(|m| m.mode.damping);
            Ok(match speeds.iter().find(|a| a.speed_kmh == kmh) {
                Some(a) => (kmh, least(&a.modes)),
                None => (kmh, least(&modes_at(c, kmh, ay)?)),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    // The first speed at which a chain mode grows, refined between it and the one before.
    let growth: Vec<f64> = speeds
        .iter()
        .map(|s| stability::largest_growth_rate(&s.modes))
        .collect();
    let critical_speed_kmh = match growth.iter().position(|&g| g >= 0.0) {
        Some(0) => Some(speeds[0].speed_kmh),
        Some(k) => stability::critical_speed(
            c,
            speeds[k - 1].speed_kmh / 3.6,
            speeds[k].speed_kmh / 3.6,
            ay,
        )
        .with_context(|| {
            format!(
                "the critical-speed search between {} and {} km/h",
                speeds[k - 1].speed_kmh,
                speeds[k].speed_kmh
            )
        })?
        .map(|u| u * 3.6),
        None => None,
    };
    let points: Vec<(f64, f64)> = speeds
        .iter()
        .filter(|s| s.speed_kmh >= 80.0)
        .filter_map(|s| least_damped(&s.modes).map(|m| (s.speed_kmh, m.mode.damping)))
        .collect();
    let extrapolated_kmh = linear::extrapolated_zero_damping_speed(&points);
    let at = || {
        format!(
            "the frequency response at {} km/h, a_y = {} m/s²",
            short(response_kmh),
            short(ay)
        )
    };
    let response_model = OperatingPoint::turn(c, response_kmh / 3.6, ay)
        .and_then(|p| linearise(c, p))
        .with_context(at)?;
    let (rwa_peak, rwa_peak_steer_axle) = response_model
        .rwa_peaks(RWA_RANGE_HZ.0, RWA_RANGE_HZ.1)
        .with_context(at)?;
    let steady = steady_state(c, response_kmh / 3.6)
        .with_context(|| format!("the steady-state gains at {response_kmh} km/h"))?;
    let prepared = response_model.response();
    let response = frequencies()
        .into_iter()
        .map(|f| Ok((f, prepared.at(f)?)))
        .collect::<std::result::Result<Vec<_>, roadtrain::stability::StabilityError>>()
        .with_context(at)?;
    Ok(Study {
        lateral_acceleration: ay,
        speeds,
        least_damping,
        critical_speed_kmh,
        extrapolated_kmh,
        response_speed_kmh: response_kmh,
        response_model,
        response,
        rwa_peak,
        rwa_peak_steer_axle,
        steady,
    })
}

/// `stability.json` (`docs/stability.schema.json`).
pub fn json(c: &Combination, s: &Study) -> Value {
    let mut least = Map::new();
    for (kmh, z) in &s.least_damping {
        least.insert(format!("{kmh}"), json!(z));
    }
    let st = &s.steady;
    json!({
        "vehicle": c.name,
        "lateral_acceleration_m_s2": s.lateral_acceleration,
        "speeds_kmh": s.speeds.iter().map(|a| a.speed_kmh).collect::<Vec<_>>(),
        "critical_speed_kmh": s.critical_speed_kmh,
        "extrapolated_zero_damping_speed_kmh": s.extrapolated_kmh,
        "least_damping": least,
        "rwa_peak": {
            "reference": "cog_to_cog",
            "value": s.rwa_peak.1,
            "frequency_hz": s.rwa_peak.0,
            "speed_kmh": s.response_speed_kmh,
        },
        "rwa_peak_steer_axle": s.rwa_peak_steer_axle.map(|(f, v)| json!({
            "reference": "steer_axle",
            "value": v,
            "frequency_hz": f,
            "speed_kmh": s.response_speed_kmh,
        })),
        "steady_state": {
            "speed_kmh": s.response_speed_kmh,
            "yaw_rate_gain_1_s": st.yaw_rate_gain,
            "lateral_acceleration_gain_m_s2_per_rad": st.lateral_acceleration_gain,
            "equivalent_wheelbase_m": st.equivalent_wheelbase,
            "understeer_gradient_deg_per_m_s2": st.understeer_gradient.to_degrees(),
            "articulation_gradient_deg_per_m_s2": st.articulation_gradient.iter().map(|g| g.to_degrees()).collect::<Vec<_>>(),
            "articulation_per_curvature_m": st.articulation_per_curvature,
        },
        "files": {
            "eigenvalues": "eigenvalues.csv",
            "frequency_response": "frequency-response.csv",
            "root_locus": "root-locus.svg",
            "damping": "damping.svg",
            "rwa": "rwa.svg",
        },
    })
}

/// `eigenvalues.csv`: one row per mode per speed.
pub fn eigenvalues_csv(c: &Combination, s: &Study) -> String {
    let mut out = String::from(
        "speed_kmh,real_1_s,imag_rad_s,frequency_hz,natural_frequency_rad_s,damping,dominant_joint,dominant_states,chain_participation\n",
    );
    for a in &s.speeds {
        for m in &a.modes {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{}",
                a.speed_kmh,
                m.mode.eigenvalue.re,
                m.mode.eigenvalue.im,
                m.mode.frequency,
                m.mode.natural_frequency,
                m.mode.damping,
                // A mode the chain takes no part in has no dominant joint (the largest of
                // shares of 1e-30 is rounding).
                if m.chain_share < CHAIN_SHARE_NONE {
                    "none".to_string()
                } else {
                    m.dominant_joint.label(c)
                },
                m.dominant.label(c),
                m.chain_share
            );
        }
    }
    out
}

/// Frequencies of the response table and plots: 0.05–3 Hz, 150 logarithmic steps.
fn frequencies() -> Vec<f64> {
    let (lo, hi) = RWA_RANGE_HZ;
    (0..=150)
        .map(|k| lo * libm::pow(hi / lo, k as f64 / 150.0))
        .collect()
}

/// `frequency-response.csv`: gain and phase of every output, RWA of a_y (CoG to CoG, and
/// referred to the steer axle) and of yaw rate.
fn response_csv(s: &Study) -> Result<String> {
    let l = &s.response_model;
    let mut out = String::from("frequency_hz");
    for name in &l.outputs {
        let (base, unit) = split_unit(name);
        let _ = write!(out, ",{base}_gain_{unit}_per_rad,{base}_phase_deg");
    }
    out.push_str(",rwa_ay,rwa_ay_steer_axle,rwa_yaw_rate\n");
    for (f, h) in &s.response {
        let _ = write!(out, "{f}");
        for z in h {
            let _ = write!(out, ",{},{}", z.norm(), z.arg().to_degrees());
        }
        let steer = l
            .rwa_steer_axle_of(h)
            .map_or(String::new(), |v| v.to_string());
        let _ = writeln!(out, ",{},{steer},{}", l.rwa_of(h), l.rwa_yaw_of(h));
    }
    Ok(out)
}

/// `unit0_yaw_rate_rad_s` → (`unit0_yaw_rate`, `rad_s`).
fn split_unit(name: &str) -> (&str, &str) {
    for unit in ["_rad_s", "_m_s2", "_rad"] {
        if let Some(base) = name.strip_suffix(unit) {
            return (base, &unit[1..]);
        }
    }
    (name, "1")
}

/// The chain's modes as scatter series, one per dominant group.
fn by_group(
    c: &Combination,
    s: &Study,
    point: impl Fn(f64, &ModeShape) -> Option<(f64, f64)>,
) -> Vec<Series<'static>> {
    let mut series: Vec<(stability::Group, Series<'static>)> = Vec::new();
    for a in &s.speeds {
        for m in a.modes.iter().filter(|m| m.is_chain()) {
            let Some(p) = point(a.speed_kmh, m) else {
                continue;
            };
            match series.iter_mut().find(|(g, _)| *g == m.dominant_joint) {
                Some((_, ser)) => ser.points.push(p),
                None => series.push((
                    m.dominant_joint,
                    Series {
                        name: m.dominant_joint.label(c),
                        points: vec![p],
                        colour: COLOURS[series.len() % COLOURS.len()],
                    },
                )),
            }
        }
    }
    series.sort_by_key(|e| e.0);
    series.into_iter().map(|e| e.1).collect()
}

/// Root locus: the chain's eigenvalues at every analysed speed.
pub fn root_locus_svg(c: &Combination, s: &Study) -> String {
    let (lo, hi) = speed_range(s);
    let poles = by_group(c, s, |_, m| {
        Some((m.mode.eigenvalue.re, m.mode.eigenvalue.im))
    });
    // The stability boundary Re = 0 across the imaginary parts drawn (a pole right of it is
    // an unstable mode).
    let (im_lo, im_hi) = poles
        .iter()
        .flat_map(|p| p.points.iter())
        .fold((0.0f64, 0.0f64), |(a, b), &(_, y)| (a.min(y), b.max(y)));
    let boundary = Series {
        name: "Re = 0: stability boundary".into(),
        points: vec![(0.0, im_lo), (0.0, im_hi)],
        colour: "#000000",
    };
    // Each chain pole at the lowest and the highest speed is labelled with its speed (the
    // upper half-plane only: the lower one mirrors it), so the locus reads in its direction.
    let mut notes = Vec::new();
    for a in [s.speeds.first(), s.speeds.last()].into_iter().flatten() {
        for m in a
            .modes
            .iter()
            .filter(|m| m.is_chain() && m.mode.eigenvalue.im >= 0.0)
        {
            let z = m.mode.eigenvalue;
            notes.push((z.re, z.im, format!("{} km/h", a.speed_kmh)));
        }
    }
    svg::chart_with_notes(
        &format!("Root locus of the chain's modes, {lo}–{hi} km/h (each mode's poles from {lo} to {hi} km/h)"),
        "real part [1/s]",
        "imaginary part [rad/s]",
        &[boundary],
        &poles,
        &notes,
    )
}

fn speed_range(s: &Study) -> (f64, f64) {
    (
        s.speeds.first().map_or(0.0, |a| a.speed_kmh),
        s.speeds.last().map_or(0.0, |a| a.speed_kmh),
    )
}

/// Damping ratio of the chain's oscillatory modes against speed, with the least damping and
/// the PBS yaw-damping limit 0.15.
pub fn damping_svg(c: &Combination, s: &Study) -> String {
    let least: Vec<(f64, f64)> = s
        .speeds
        .iter()
        .filter_map(|a| least_damped(&a.modes).map(|m| (a.speed_kmh, m.mode.damping)))
        .collect();
    let (lo, hi) = speed_range(s);
    let lines = [
        Series {
            name: "least damping".into(),
            points: least,
            colour: "#333",
        },
        Series {
            name: "PBS YDC limit 0.15".into(),
            points: vec![(lo, 0.15), (hi, 0.15)],
            colour: "#aaa",
        },
    ];
    svg::chart(
        "Damping ratio of the chain's oscillatory modes",
        "speed [km/h]",
        "damping ratio [-]",
        &lines,
        &by_group(c, s, |u, m| {
            (m.mode.eigenvalue.im > 0.0).then_some((u, m.mode.damping))
        }),
    )
}

/// RWA(f) of lateral acceleration and of yaw rate at the response speed.
pub fn rwa_svg(s: &Study) -> Result<String> {
    let l = &s.response_model;
    let ay: Vec<(f64, f64)> = s.response.iter().map(|(f, h)| (*f, l.rwa_of(h))).collect();
    let yaw: Vec<(f64, f64)> = s
        .response
        .iter()
        .map(|(f, h)| (*f, l.rwa_yaw_of(h)))
        .collect();
    let steer: Vec<(f64, f64)> = s
        .response
        .iter()
        .filter_map(|(f, h)| Some((*f, l.rwa_steer_axle_of(h)?)))
        .collect();
    Ok(svg::line_chart(
        &format!(
            "Rearward amplification at {} km/h: peak {:.3} at {:.3} Hz (CoG to CoG)",
            s.response_speed_kmh, s.rwa_peak.1, s.rwa_peak.0
        ),
        "steer frequency [Hz]",
        "RWA [-]",
        &[
            Series {
                name: "lateral acceleration, CoG to CoG".into(),
                points: ay,
                colour: COLOURS[0],
            },
            Series {
                name: "lateral acceleration, last CoG / steer axle (PBS)".into(),
                points: steer,
                colour: COLOURS[2],
            },
            Series {
                name: "yaw rate".into(),
                points: yaw,
                colour: COLOURS[1],
            },
        ],
    ))
}

/// Writes the study's files into `dir` (created if missing).
#[cfg(unix)]
pub fn write(c: &Combination, s: &Study, dir: &std::path::Path) -> Result<()> {
    output::create_dir(dir)?;
    write_to(c, s, &output::Dir(dir))
}

/// Writes the study's files into `out`: eigenvalues.csv, frequency-response.csv,
/// root-locus.svg, damping.svg, rwa.svg and stability.json.
pub fn write_to(c: &Combination, s: &Study, out: &dyn output::Sink) -> Result<()> {
    out.text("eigenvalues.csv", &eigenvalues_csv(c, s))?;
    out.text("frequency-response.csv", &response_csv(s)?)?;
    out.text("root-locus.svg", &root_locus_svg(c, s))?;
    out.text("damping.svg", &damping_svg(c, s))?;
    out.text("rwa.svg", &rwa_svg(s)?)?;
    out.text(
        "stability.json",
        &serde_json::to_string_pretty(&json(c, s))?,
    )?;
    Ok(())
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("none".into(), |v| format!("{v:.digits$}"))
}

/// The terminal summary.
/// What the study linearised about, in words.
fn about(s: &Study) -> String {
    if s.lateral_acceleration == 0.0 {
        "straight running".into()
    } else {
        format!(
            "steady turns at a_y = {} m/s² ({})",
            short(s.lateral_acceleration),
            if s.lateral_acceleration > 0.0 {
                "left"
            } else {
                "right"
            }
        )
    }
}

/// The study as a table for the terminal: per speed, the least-damped chain mode.
pub fn table(c: &Combination, s: &Study) -> String {
    let mut out = format!(
        "{}, linearised about {}\n{:>9} {:>10} {:>9}  {}\n",
        c.name,
        about(s),
        "speed",
        "frequency",
        "damping",
        "least-damped chain mode"
    );
    for a in &s.speeds {
        match least_damped(&a.modes) {
            Some(m) => {
                let _ = writeln!(
                    out,
                    "{:>5} km/h {:>7.3} Hz {:>9.3}  {}",
                    a.speed_kmh,
                    m.mode.frequency,
                    m.mode.damping,
                    m.dominant_joint.label(c)
                );
            }
            None => {
                let _ = writeln!(out, "{:>5} km/h  no oscillatory chain mode", a.speed_kmh);
            }
        }
    }
    let (lo, hi) = speed_range(s);
    let _ = writeln!(
        out,
        "critical speed (zero damping) in {lo}–{hi} km/h: {}",
        fmt_opt(s.critical_speed_kmh, 1)
    );
    let _ = writeln!(
        out,
        "ISO 14791 extrapolated zero-damping speed: {} km/h",
        fmt_opt(s.extrapolated_kmh, 1)
    );
    for (kmh, z) in &s.least_damping {
        let _ = writeln!(out, "least damping at {kmh} km/h: {}", fmt_opt(*z, 3));
    }
    // On the dynamic roll model: the least-damped roll mode at the report speeds swept.
    for a in s
        .speeds
        .iter()
        .filter(|a| REPORT_SPEEDS_KMH.contains(&a.speed_kmh))
    {
        if let Some(m) = stability::least_damped_roll(&a.modes) {
            let _ = writeln!(
                out,
                "least-damped roll mode at {} km/h: {:.3} Hz, damping {:.3}",
                a.speed_kmh, m.mode.frequency, m.mode.damping
            );
        }
    }
    let _ = writeln!(
        out,
        "RWA peak at {} km/h, CoG to CoG (last unit / first unit): {:.3} at {:.3} Hz",
        s.response_speed_kmh, s.rwa_peak.1, s.rwa_peak.0
    );
    if let Some((f, v)) = s.rwa_peak_steer_axle {
        let _ = writeln!(
            out,
            "RWA peak at {} km/h, PBS reference (last unit's CoG / steer axle): {v:.3} at {f:.3} Hz",
            s.response_speed_kmh
        );
    }
    let st = &s.steady;
    let _ = writeln!(
        out,
        "steady state at {} km/h: yaw-rate gain {:.3} 1/s, understeer gradient {:.3} deg/(m/s²), equivalent wheelbase {:.2} m",
        s.response_speed_kmh,
        st.yaw_rate_gain,
        st.understeer_gradient.to_degrees(),
        st.equivalent_wheelbase
    );
    out
}

/// The report section: the numbers and the three plots.
pub fn html_section(c: &Combination, s: &Study) -> Result<String> {
    let mut h = String::from(r#"<h2 id="stability">Stability (linearised)</h2>"#);
    let (lo, hi) = speed_range(s);
    let _ = write!(
        h,
        "<p>The nonlinear model linearised (exact Jacobian) about {} at {lo}–{hi} km/h; modes are named by the states that carry them (participation factors).</p><table id=\"stability-table\"><tbody>",
        esc(&about(s))
    );
    let mut row = |k: &str, v: String| {
        let _ = write!(
            h,
            "<tr><td>{}</td><td class=\"num\">{}</td></tr>",
            esc(k),
            esc(&v)
        );
    };
    let kmh = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v:.1} km/h"));
    row(
        &format!("critical speed in {lo}–{hi} km/h"),
        kmh(s.critical_speed_kmh),
    );
    row(
        "ISO 14791 extrapolated zero-damping speed",
        kmh(s.extrapolated_kmh),
    );
    for (kmh, z) in &s.least_damping {
        row(&format!("least damping at {kmh} km/h"), fmt_opt(*z, 3));
    }
    row(
        &format!(
            "RWA peak at {} km/h, CoG to CoG (last unit / first unit)",
            s.response_speed_kmh
        ),
        format!("{:.3} at {:.3} Hz", s.rwa_peak.1, s.rwa_peak.0),
    );
    if let Some((f, v)) = s.rwa_peak_steer_axle {
        row(
            &format!(
                "RWA peak at {} km/h, PBS reference (last unit's CoG / steer axle)",
                s.response_speed_kmh
            ),
            format!("{v:.3} at {f:.3} Hz"),
        );
    }
    row(
        "understeer gradient (linear)",
        format!(
            "{:.3} deg/(m/s²)",
            s.steady.understeer_gradient.to_degrees()
        ),
    );
    h.push_str("</tbody></table>");
    h.push_str(&root_locus_svg(c, s));
    h.push_str(&damping_svg(c, s));
    h.push_str(&rwa_svg(s)?);
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_lists_are_inclusive_and_checked() {
        assert_eq!(parse_speeds("20:40:10").unwrap(), vec![20.0, 30.0, 40.0]);
        assert_eq!(parse_speeds("80:80:5").unwrap(), vec![80.0]);
        for bad in ["20:140", "a:b:c", "0:10:1", "50:40:5", "10:20:0"] {
            assert!(parse_speeds(bad).is_err(), "{bad}");
        }
    }
}
