//! A controller in the loop: active steering of the EMS semitrailer's rear axle in the PBS
//! lane change at 88 km/h, written against roadtrain's stepping simulator (README.md beside
//! this file). Usage: `cargo run --release --example active_trailer_steering -- OUT_DIR`.
//!
//! The driver is the PBS lane change's own (its path follower, calibrated on the passive
//! vehicle). Every 10 ms the controller reads the yaw rates of the truck and the semitrailer
//! and steers the semitrailer's rear axle against their difference, δ₃ = k (ω₂ − ω₀), within
//! ±10°: a semitrailer that swings out further than the truck turns is steered back. The
//! passive run holds the same axle straight (the EMS on fixed axles). Both runs' rearward
//! amplification — peak a_y of the semitrailer's CoG over peak a_y of the steer axle, as the
//! PBS test measures it — is printed and drawn.

use std::fmt::Write as _;
use std::path::PathBuf;

use roadtrain::manoeuvre;
use roadtrain::simulator::Simulator;
use roadtrain::vehicle::presets;

/// Controller gain k \[s\] (rad of axle steer per rad/s of yaw-rate difference).
const GAIN: f64 = 0.6;
/// Largest axle angle the controller asks for \[rad\].
const LIMIT: f64 = 0.17;
/// Communication step \[s\].
const STEP: f64 = 0.01;
const AXLE: &str = "axle_semitrailer_a3_steer_rad";

/// One run's time histories: t, semitrailer a_y, steer-axle a_y, axle angle.
struct History {
    t: Vec<f64>,
    ay_last: Vec<f64>,
    ay_steer: Vec<f64>,
    axle: Vec<f64>,
}

impl History {
    fn rearward_amplification(&self) -> f64 {
        let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        peak(&self.ay_last) / peak(&self.ay_steer)
    }
}

fn run(active: bool) -> Result<History, Box<dyn std::error::Error>> {
    let c = presets::load("ems-steered-semitrailer-axle").ok_or("no preset")??;
    let m = manoeuvre::find("pbs-lane-change").ok_or("no manoeuvre")?;
    let values = m.values(&[("speed_kmh".into(), 88.0)])?;
    let prepared = m.prepare(&c, &values)?;
    let mut sim = Simulator::with_inputs(&c, &prepared.inputs, &prepared.settings)?;
    let mut h = History {
        t: vec![],
        ay_last: vec![],
        ay_steer: vec![],
        axle: vec![],
    };
    let end = prepared.settings.duration;
    let mut t = 0.0;
    let mut k = 0usize;
    while t < end - 1e-9 {
        let delta = if active {
            let (r0, r2) = (
                sim.output("unit0_yaw_rate_rad_s").ok_or("r0")?,
                sim.output("unit2_yaw_rate_rad_s").ok_or("r2")?,
            );
            (GAIN * (r2 - r0)).clamp(-LIMIT, LIMIT)
        } else {
            0.0
        };
        sim.set_input(AXLE, delta)?;
        k += 1;
        t = k as f64 * STEP;
        let a = sim.advance_to(t.min(end))?;
        if let Some(stop) = a.stop {
            return Err(format!("the run did not complete: {stop} at t = {:.3} s", a.time).into());
        }
        h.t.push(t);
        h.ay_last.push(sim.output("unit2_ay_m_s2").ok_or("ay2")?);
        h.ay_steer
            .push(sim.output("steer_axle_ay_m_s2").ok_or("ays")?);
        h.axle.push(delta);
    }
    Ok(h)
}

/// A small SVG of the semitrailer's lateral acceleration in both runs and the axle angle.
fn plot(passive: &History, active: &History) -> String {
    let (w, ht, l, r, top, b) = (760.0, 390.0, 60.0, 20.0, 40.0, 90.0);
    let t1 = passive.t.last().copied().unwrap_or(1.0);
    let span = passive
        .ay_last
        .iter()
        .chain(&active.ay_last)
        .chain(&passive.ay_steer)
        .fold(0.1f64, |m, v| m.max(v.abs()));
    let x = |t: f64| l + t / t1 * (w - l - r);
    let y = |a: f64| top + (1.0 - (a / span + 1.0) / 2.0) * (ht - top - b);
    let line = |t: &[f64], v: &[f64], colour: &str, dash: &str| {
        let pts: Vec<String> = t
            .iter()
            .zip(v)
            .map(|(t, a)| format!("{:.1},{:.1}", x(*t), y(*a)))
            .collect();
        format!(
            r#"<polyline fill="none" stroke="{colour}" stroke-width="1.6"{dash} points="{}"/>"#,
            pts.join(" ")
        )
    };
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {ht}" font-family="sans-serif" font-size="11"><title>active semitrailer steering, PBS lane change at 88 km/h</title>"#
    );
    let _ = write!(
        s,
        r##"<text x="{l}" y="18" font-size="13" font-weight="600">EMS, PBS lane change at 88 km/h: lateral acceleration [m/s²] against time [s]</text>"##
    );
    let _ = write!(
        s,
        r##"<rect x="{l}" y="{top}" width="{}" height="{}" fill="none" stroke="#999"/>"##,
        w - l - r,
        ht - top - b
    );
    let _ = write!(
        s,
        r##"<line x1="{l}" y1="{0:.1}" x2="{1}" y2="{0:.1}" stroke="#ccc"/>"##,
        y(0.0),
        w - r
    );
    for k in 0..=(t1 as usize) {
        let _ = write!(
            s,
            r##"<text x="{:.1}" y="{}" text-anchor="middle" fill="#444">{k}</text>"##,
            x(k as f64),
            ht - b + 14.0
        );
    }
    for a in [-span, 0.0, span] {
        let _ = write!(
            s,
            r##"<text x="{}" y="{:.1}" text-anchor="end" fill="#444">{a:.2}</text>"##,
            l - 4.0,
            y(a) + 4.0
        );
    }
    s.push_str(&line(
        &passive.t,
        &passive.ay_steer,
        "#888",
        r#" stroke-dasharray="5 3""#,
    ));
    s.push_str(&line(&passive.t, &passive.ay_last, "#d62728", ""));
    s.push_str(&line(&active.t, &active.ay_last, "#1f77b4", ""));
    let legend = [
        ("#888", "steer axle (passive run)".to_string()),
        (
            "#d62728",
            format!(
                "semitrailer, axle held straight: RA {:.3}",
                passive.rearward_amplification()
            ),
        ),
        (
            "#1f77b4",
            format!(
                "semitrailer, axle steered by the controller: RA {:.3}",
                active.rearward_amplification()
            ),
        ),
    ];
    for (k, (c, text)) in legend.iter().enumerate() {
        let yy = ht - b + 40.0 + 15.0 * k as f64;
        let xx = l;
        let _ = write!(
            s,
            r#"<line x1="{xx}" y1="{0}" x2="{1}" y2="{0}" stroke="{c}" stroke-width="2"/><text x="{2}" y="{3}">{text}</text>"#,
            yy - 4.0,
            xx + 18.0,
            xx + 22.0,
            yy
        );
    }
    s.push_str("</svg>\n");
    s
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "active-trailer-steering".into()),
    );
    std::fs::create_dir_all(&out)?;
    let started = std::time::Instant::now();
    let passive = run(false)?;
    let active = run(true)?;
    let seconds = started.elapsed().as_secs_f64();
    let (ra_p, ra_a) = (
        passive.rearward_amplification(),
        active.rearward_amplification(),
    );
    let peak_axle = active.axle.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!("rearward amplification, axle held straight:       {ra_p:.3}");
    println!(
        "rearward amplification, axle steered (k = {GAIN} s): {ra_a:.3}  ({:+.1} %)",
        100.0 * (ra_a / ra_p - 1.0)
    );
    println!(
        "largest axle angle asked for: {:.2}°",
        peak_axle.to_degrees()
    );
    println!(
        "two closed-loop runs of {:.1} s each at {STEP} s steps in {seconds:.2} s",
        passive.t.last().unwrap_or(&0.0)
    );
    let path = out.join("active-trailer-steering.svg");
    std::fs::write(&path, plot(&passive, &active))?;
    println!("figure: {}", path.display());
    if ra_a >= ra_p {
        return Err("the controller did not lower the rearward amplification".into());
    }
    Ok(())
}
