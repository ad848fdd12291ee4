//! The recorder: the output columns of a run (`docs/output-columns.md`), evaluated sample by
//! sample from the model.

use super::model::Model;
use super::settings::MAX_VALUES_IN_MEMORY;
use crate::chain::{Vec2, MAX_UNITS};
use crate::integrate::OdeSystem;
use crate::powertrain::Phase;
use crate::trajectory::{Column, StopReason};
use crate::vehicle::Combination;

/// Where a streamed run's samples go, one row at a time (the columns of
/// [`Trajectory::columns`], in order); an error ends the run as [`StopReason::Interrupted`].
pub type Sink<'s> = &'s mut dyn FnMut(&[f64]) -> Result<(), String>;

/// Records the output columns (see `docs/output-columns.md`): kept in memory, passed to a
/// sink, or only the last row kept ([`Recorder::last_only`]).
pub(crate) struct Recorder<'s> {
    pub(crate) columns: Vec<Column>,
    pub(super) scratch: Vec<f64>,
    pub(super) effective: Vec<f64>,
    /// Friction use of every wheel at the last sample.
    pub(crate) friction_use: Vec<f64>,
    /// The last row.
    pub(crate) row: Vec<f64>,
    pub(super) sink: Option<Sink<'s>>,
    /// Keep the rows (a run) or only the last (the stepping simulator).
    pub(super) keep: bool,
    /// Samples recorded so far, and the time of the last.
    pub(super) samples: usize,
    pub(super) last_t: f64,
}

/// `unit_a{k}` label of every axle, global order.
pub(super) fn axle_labels(c: &Combination) -> Vec<String> {
    c.units
        .iter()
        .flat_map(|u| (1..=u.axles.len()).map(move |k| format!("{}_a{k}", u.name)))
        .collect()
}

impl<'s> Recorder<'s> {
    pub(crate) fn new(model: &Model, sink: Option<Sink<'s>>) -> Self {
        let c = &model.combination;
        let mut cols: Vec<(String, &'static str)> =
            vec![("t_s".into(), "s"), ("steer_rad".into(), "rad")];
        for i in 0..c.n_units() {
            for (q, u) in [
                ("x_m", "m"),
                ("y_m", "m"),
                ("heading_rad", "rad"),
                ("yaw_rate_rad_s", "rad/s"),
                ("vx_m_s", "m/s"),
                ("vy_m_s", "m/s"),
                ("ax_m_s2", "m/s²"),
                ("ay_m_s2", "m/s²"),
            ] {
                cols.push((format!("unit{i}_{q}"), u));
            }
        }
        for j in 1..c.n_units() {
            cols.push((format!("phi{j}_rad"), "rad"));
            cols.push((format!("phi{j}_rate_rad_s"), "rad/s"));
            cols.push((format!("coupling{j}_fx_n"), "N"));
            cols.push((format!("coupling{j}_fy_n"), "N"));
        }
        for w in &c.wheels {
            for (q, u) in [
                ("steer_rad", "rad"),
                ("fx_n", "N"),
                ("fy_n", "N"),
                ("fz_n", "N"),
                ("slip_rad", "rad"),
                ("slip_ratio", "-"),
                ("friction_use", "-"),
            ] {
                cols.push((format!("wheel_{}_{q}", w.name), u));
            }
        }
        let labels = axle_labels(c);
        for h in &model.driveline.hubs {
            let name = h.name(c);
            cols.push((format!("hub_{name}_omega_rad_s"), "rad/s"));
            cols.push((format!("hub_{name}_brake_n_m"), "N·m"));
        }
        for a in &labels {
            cols.push((format!("axle_{a}_fz_n"), "N"));
            cols.push((format!("axle_{a}_ltr"), "-"));
        }
        for g in 0..model.transfer.n_groups() {
            cols.push((format!("roll_group{g}_ltr"), "-"));
            cols.push((format!("roll_group{g}_roll_rad"), "rad"));
        }
        if let Some(r) = &model.roll_dynamics {
            // Dynamic roll: each body's sprung roll, each axle's roll on its tyres.
            for b in 0..r.n_bodies() {
                cols.push((format!("roll_body{b}_rad"), "rad"));
            }
            for a in &labels {
                cols.push((format!("axle_{a}_roll_rad"), "rad"));
            }
        }
        if model.steer_axle_x.is_some() {
            cols.push(("steer_axle_x_m".into(), "m"));
            cols.push(("steer_axle_y_m".into(), "m"));
            cols.push(("steer_axle_ay_m_s2".into(), "m/s²"));
        }
        if model.follower.is_some() || model.reverser.is_some() {
            cols.push(("driver_ref_x_m".into(), "m"));
            cols.push(("driver_ref_y_m".into(), "m"));
            cols.push(("driver_lateral_error_m".into(), "m"));
            cols.push(("driver_station_m".into(), "m"));
            cols.push(("steer_command_rad".into(), "rad"));
        }
        if model.powertrain.is_some() {
            cols.push(("engine_speed_rpm".into(), "rpm"));
            cols.push(("engine_torque_n_m".into(), "N·m"));
            cols.push(("gear".into(), "-"));
            cols.push(("clutch_slip_rpm".into(), "rpm"));
            cols.push(("driveline_torque_n_m".into(), "N·m"));
        }
        cols.push(("drive_force_n".into(), "N"));
        cols.push(("speed_error_integral_m".into(), "m"));
        cols.push(("kinetic_energy_j".into(), "J"));
        Recorder {
            columns: cols
                .into_iter()
                .map(|(name, unit)| Column {
                    name,
                    unit,
                    values: Vec::new(),
                })
                .collect(),
            scratch: vec![0.0; model.state_len()],
            effective: vec![0.0; model.transfer.n_axles()],
            friction_use: vec![0.0; c.wheels.len()],
            row: Vec::new(),
            sink,
            keep: true,
            samples: 0,
            last_t: f64::NEG_INFINITY,
        }
    }

    /// A recorder that keeps only the last row (the stepping simulator's outputs).
    pub(crate) fn last_only(model: &Model) -> Recorder<'static> {
        let mut r = Recorder::new(model, None);
        r.keep = false;
        r
    }

    /// Evaluates the model at (t, y) and appends one row (or passes it to the sink). A row
    /// with a value that is not finite is not recorded: the run ends as diverged, naming its
    /// first such column; so does a failed sink (interrupted) or a full memory budget.
    pub(crate) fn record(
        &mut self,
        model: &mut Model,
        t: f64,
        y: &[f64],
    ) -> Result<(), StopReason> {
        model.rhs(t, y, &mut self.scratch);
        let n = model.n;
        let s = model.speeds(y);
        let d = &model.dynamics;
        let mut acc: [Vec2; MAX_UNITS] = [[0.0; 2]; MAX_UNITS];
        d.com_accelerations(&model.pose, s, &model.sdot, &model.motion, &mut acc);
        let mut coupling = [[0.0; 2]; MAX_UNITS];
        d.coupling_forces(&acc, &model.loads, &mut coupling);
        let (sin0, cos0) = libm::sincos(y[2]);
        let row = &mut self.row;
        row.clear();
        row.push(t);
        row.push(model.delta);
        let pose = &model.pose;
        for i in 0..n {
            let r = pose.com[i];
            row.push(y[0] + cos0 * r[0] - sin0 * r[1]);
            row.push(y[1] + sin0 * r[0] + cos0 * r[1]);
            row.push(y[2] + pose.psi[i]);
            row.push(model.motion.yaw_rate[i]);
            let v = pose.to_unit(i, model.motion.com_velocity[i]);
            row.push(v[0]);
            row.push(v[1]);
            let a = pose.to_unit(i, acc[i]);
            row.push(a[0]);
            row.push(a[1]);
        }
        for j in 1..n {
            row.push(y[2 + j]);
            row.push(s[2 + j]);
            let f = pose.to_unit(j - 1, coupling[j]);
            row.push(f[0]);
            row.push(f[1]);
        }
        for (k, w) in model.wheels.state.iter().enumerate() {
            row.push(w.steer);
            row.push(w.forces.longitudinal);
            row.push(w.forces.lateral);
            row.push(w.fz);
            row.push(w.slip.slip_angle());
            row.push(w.slip.slip_ratio);
            let use_ = model.wheels.friction_use(k, model.friction[k]);
            self.friction_use[k] = use_;
            row.push(use_);
        }
        let l = model.layout;
        for (h, hub) in model.driveline.hubs.iter().enumerate() {
            // Quasi-static wheels spin at their solved rolling speed, not a state.
            row.push(match model.quasi_static {
                Some(_) => model.rolling_speed[hub.wheels[0]] / hub.radius,
                None => y[l.spin + h],
            });
            row.push(model.hub_brake[h]);
        }
        model
            .transfer
            .effective_loads(&model.axle_load, &mut self.effective);
        let (load, transfer) = (&self.effective, &model.axle_transfer);
        let ng = model.transfer.n_groups();
        let mut group = [(0.0, 0.0); MAX_UNITS];
        for k in 0..load.len() {
            let (right, left) = axle_sides(load[k], transfer[k]);
            row.push(left + right);
            row.push(ltr(left, right));
            let g = &mut group[model.transfer.axle_group(k)];
            g.0 += left;
            g.1 += right;
        }
        for (g, &(left, right)) in group.iter().enumerate().take(ng) {
            row.push(ltr(left, right));
            row.push(model.roll[g]);
        }
        if let Some(r) = &model.roll_dynamics {
            for b in 0..r.n_bodies() {
                row.push(r.body_roll(&y[l.roll..], b));
            }
            for k in 0..load.len() {
                row.push(r.axle_roll(k, y[l.transfer + k]));
            }
        }
        if let Some(x) = model.steer_axle_x {
            // The steer-axle centre: position, and lateral acceleration in the unit frame,
            // a_P = a_C0 + ω̇ z×r − ω² r.
            let r = [x, 0.0];
            row.push(y[0] + cos0 * r[0] - sin0 * r[1]);
            row.push(y[1] + sin0 * r[0] + cos0 * r[1]);
            let w = model.motion.yaw_rate[0];
            let wdot = model.sdot[2];
            row.push(acc[0][1] + wdot * r[0] - w * w * r[1]);
        }
        if model.follower.is_some() || model.reverser.is_some() {
            row.push(model.driver_point[0]);
            row.push(model.driver_point[1]);
            row.push(model.driver_out.lateral_error);
            row.push(y[l.driver]);
            row.push(model.driver_out.command);
        }
        if let Some(p) = &model.powertrain {
            let n = y[l.engine];
            let slip = match model.mode.phase {
                Phase::Locked => 0.0,
                _ => n - p.ratio(model.mode.gear) * model.driven_hub_speed(y),
            };
            row.push(n / crate::powertrain::RPM);
            row.push(model.flow.engine);
            row.push((model.mode.gear + 1) as f64);
            row.push(slip / crate::powertrain::RPM);
            row.push(model.driveline_torque);
        }
        row.push(model.drive_force);
        row.push(y[l.integral]);
        row.push(d.kinetic_energy(&model.motion));
        wheels_balanced(model, t)?;
        if let Some(bad) = row.iter().position(|v| !v.is_finite()) {
            return Err(StopReason::Diverged {
                reason: format!(
                    "the output `{}` is not finite at t = {t:.6} s",
                    self.columns[bad].name
                ),
            });
        }
        match &mut self.sink {
            Some(sink) => sink(row).map_err(|reason| StopReason::Interrupted { reason })?,
            None if !self.keep => {}
            None => {
                if (self.samples + 1) * row.len() > MAX_VALUES_IN_MEMORY {
                    return Err(StopReason::Budget {
                        what: format!(
                            "{} samples of {} columns fill the in-memory output ({MAX_VALUES_IN_MEMORY} values); record less often or stream the output",
                            self.samples,
                            row.len()
                        ),
                    });
                }
                for (c, &v) in self.columns.iter_mut().zip(row.iter()) {
                    c.values.push(v);
                }
            }
        }
        self.samples += 1;
        self.last_t = t;
        Ok(())
    }
}

/// Quasi-static wheels: the run ends where a hub's torque asks for more than its tyres can
/// give (`wheel_slip.rs`).
fn wheels_balanced(model: &Model, t: f64) -> Result<(), StopReason> {
    match model.quasi_static.as_ref().and_then(|qs| qs.saturated) {
        None => Ok(()),
        Some(h) => Err(StopReason::WheelModel {
            reason: format!(
                "at t = {t:.6} s the torque on hub {} asks for more longitudinal force than its tyres can give (the wheel would lock or spin), which a quasi-static wheel cannot follow; run it with wheels = \"dynamic\"",
                model.driveline.hubs[h].name(&model.combination)
            ),
        }),
    }
}

/// (right, left) side loads of an axle with load `n` and transfer `d` to the right \[N\].
fn axle_sides(n: f64, d: f64) -> (f64, f64) {
    let n = n.max(0.0);
    let d = d.clamp(-0.5 * n, 0.5 * n);
    (0.5 * n + d, 0.5 * n - d)
}

/// Load transfer ratio (F_z,right − F_z,left)/(F_z,right + F_z,left): ±1 when a side lifts.
fn ltr(left: f64, right: f64) -> f64 {
    if left + right > 0.0 {
        (right - left) / (left + right)
    } else {
        0.0
    }
}
