//! The high-speed families' measures: the PBS and ISO 14791 lane changes (rearward
//! amplification, HSTO, the steer axle's path error), the pulse's yaw damping and the steady
//! circle (high-speed off-tracking, understeer and articulation gradients), and the straight
//! path's swept width (TASP).

use super::findings::{Findings, Found};
use super::low_speed::arc_centre;
use super::*;
use crate::loads::GRAVITY;
use crate::manoeuvre::{self, Run};
use crate::measure::{
    high_speed_offtracking, hsto, rearward_amplification, rearward_amplification_yaw, tasp,
    yaw_damping, Damping, Geometry, SteadyGradients,
};
use crate::trajectory::Trajectory;
use crate::vehicle::spec::RollModel;
use crate::vehicle::Combination;

impl Findings {
    /// The PBS lane change: the steer axle's miss of the prescribed path, and RA and HSTO when
    /// the run kept to it.
    pub(super) fn lane_change(&mut self, c: &Combination, r: &Run, t: &Trajectory) {
        let n = c.n_units();
        let g = Geometry::new(c, t);
        // The miss of the prescribed path (the driver may have followed a corrected one).
        let prescribed = r
            .prescribed
            .as_ref()
            .or(r.inputs.driver.as_ref().map(|d| &d.path));
        let miss = prescribed.map(|p| {
            manoeuvre::steer_axle_miss(t, p, 0.5)
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
        });
        if let Some(e) = miss {
            self.push(
                "steer_axle_path_error",
                e,
                "largest lateral distance of the steer-axle centre from the prescribed lane-change path (the PBS test wants it within 25–30 mm)".into(),
            );
        }
        match miss {
            Some(e) if e > PATH_TOLERANCE => {
                let why = format!("the steer axle missed the prescribed path by {:.0} mm (the PBS test allows {:.0} mm): the driver could not hold this vehicle on it, so the run is not the prescribed test", e * 1000.0, PATH_TOLERANCE * 1000.0);
                self.missed.push(("rearward_amplification", why.clone()));
                self.missed.push(("hsto", why));
            }
            _ => {
                self.push(
                    "rearward_amplification",
                    rearward_amplification(t, n),
                    format!(
                        "peak a_y of the last unit's CoG / peak a_y of the steer axle ({:.4} g)",
                        crate::measure::peak(t, "steer_axle_ay_m_s2") / GRAVITY
                    ),
                );
                self.push(
                    "hsto",
                    hsto(&g, t),
                    "overshoot of the last axle beyond the steer axle's final offset".into(),
                );
            }
        }
    }

    /// The ISO 14791 lane change: RA on yaw rates and its HSTO.
    pub(super) fn iso_lane_change(&mut self, c: &Combination, t: &Trajectory) {
        let n = c.n_units();
        let g = Geometry::new(c, t);
        self.push(
            "rearward_amplification_yaw_iso",
            rearward_amplification_yaw(t, n),
            "peak yaw rate of the last unit / of the first".into(),
        );
        self.push(
            "hsto_iso",
            hsto(&g, t),
            "overshoot of the last axle beyond the steer axle's final offset, ISO 14791 lane change".into(),
        );
    }

    /// The pulse steer: the yaw damping of the free decay (or its lower bound).
    pub(super) fn pulse(&mut self, c: &Combination, r: &Run, t: &Trajectory) {
        let n = c.n_units();
        let end = match r.inputs.steer {
            crate::driver::SteerInput::Pulse {
                duration, start, ..
            } => start + duration,
            _ => 0.0,
        };
        let how = format!(
            "least damping ratio of the articulation angles' free decay (half-period peak ratios), pulse of {:.3} g peak steer-axle a_y",
            crate::measure::peak(t, "steer_axle_ay_m_s2") / GRAVITY
        );
        match yaw_damping(t, n, end) {
            Some(Damping::Ratio(z)) => self.push("yaw_damping", z, how),
            Some(Damping::AtLeast { zeta, half_periods }) => self.bounds.push((
                "yaw_damping",
                Found::AtLeast(
                    zeta,
                    format!(
                        "the sway decays below 5 % within {half_periods} half-period{}, too fast to count three peak ratios: YDC > {zeta:.2}",
                        if half_periods == 1 { "" } else { "s" }
                    ),
                ),
                how,
            )),
            None => {}
        }
    }

    /// The steady circle: high-speed off-tracking at 0.2 g and the steady gradients.
    pub(super) fn steady_circle(&mut self, c: &Combination, r: &Run, t: &Trajectory) {
        let n = c.n_units();
        let g = Geometry::new(c, t);
        if let Some(p) = placed(r, t) {
            let centre = arc_centre(&p);
            let radius = 1.0 / p.path.at(p.path.length() / 2.0).curvature.abs();
            if let Some(o) =
                high_speed_offtracking(&g, t.get("steer_axle_ay_m_s2"), centre, 0.2 * GRAVITY)
            {
                self.push("high_speed_offtracking", o, format!("steer-axle radius − last-axle radius at a_y = 0.2 g on R = {radius:.0} m (negative: the rear runs outside)"));
            }
        }
        if let Some(gr) = SteadyGradients::of(t, n) {
            self.push(
                "understeer_gradient",
                gr.understeer.to_degrees(),
                "dδ/da_y of the steer angle against the steer-axle a_y, 0.5 … 2.5 m/s²".into(),
            );
            for (j, v) in gr.articulation.iter().enumerate() {
                let id = format!("articulation_gradient_{}", j + 1);
                if let Some(d) = MEASURES.iter().find(|d| d.id == id) {
                    self.push(
                        d.id,
                        v.to_degrees(),
                        format!("dφ{}/da_y, 0.5 … 2.5 m/s²", j + 1),
                    );
                }
            }
        }
    }

    /// The straight path: the total swept width over the test length (TASP).
    pub(super) fn tasp(&mut self, c: &Combination, r: &Run, t: &Trajectory) {
        let m = manoeuvre::find("tasp").expect("catalogue manoeuvre");
        let (from, to) = manoeuvre::tasp::tasp_window(&m.values(&[]).expect("defaults"));
        match tasp(c, &r.inputs, t, (from, to)) {
            Ok(w) => {
                let vx = t.get("unit0_vx_m_s");
                let speed = vx.iter().sum::<f64>() / vx.len() as f64 * 3.6;
                let roll = match r.settings.roll.unwrap_or(c.spec.roll) {
                    RollModel::Dynamic => "dynamic",
                    RollModel::QuasiStatic => "quasi-static",
                };
                self.push(
                    "tasp",
                    w.width,
                    format!(
                        "leftmost − rightmost body corner or tyre edge, {:+.3} … {:+.3} m from the line the steer axle follows (within {:.0} mm), while it covered {from:.0} … {to:.0} m at {speed:.1} km/h on a road falling {:.0} % to the right over {}; {roll} roll",
                        w.left,
                        w.right,
                        w.steer_axle_error * 1000.0,
                        r.inputs.road.cross_slope.at(0.0) * 100.0,
                        road_words(r),
                    ),
                );
            }
            Err(e) => self.missed.push(("tasp", format!("{e}"))),
        }
    }
}

/// The rough road of a run, in words.
fn road_words(r: &Run) -> String {
    match &r.inputs.road.roughness {
        Some(p) => format!(
            "a two-track profile of rms elevation {:.1} mm and rms road roll {:.2}°",
            p.elevation_rms().0 * 1000.0,
            p.roll_rms().to_degrees()
        ),
        None => "a smooth road".into(),
    }
}
