//! The simulation: a combination, its inputs and an end time in; a [`Trajectory`] out.
//!
//! State y = (x, y, ϑ0, φ1 … φ_{N−1}, v0, u0, ω0, φ̇1 … φ̇_{N−1}, ∫e): the world position and
//! heading of the towing unit's centre of gravity (Eq. 3), the articulation angles, the
//! generalised speeds and the speed controller's integral. The right-hand side is
//! [`Model::rhs`]; it allocates nothing.

use crate::chain::{Motion, Pose, Vec2, MAX_DOF, MAX_UNITS};
use crate::driver::{SpeedController, SteerInput};
use crate::dynamics::{Dynamics, UnitLoad};
use crate::forces::WheelForces;
use crate::integrate::{locate_root, DormandPrince, OdeSystem, Rk4, StepError, Stepper};
use crate::trajectory::{Column, StopReason, Trajectory};
use crate::vehicle::Combination;

/// Time-stepping method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Fixed-step RK4 with step `h` \[s\].
    Rk4 {
        /// Step \[s\].
        h: f64,
    },
    /// Adaptive Dormand–Prince 5(4).
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step \[s\].
        h_max: f64,
    },
}

impl Default for Method {
    /// DP5(4), rtol 1e-6, atol 1e-8, steps ≤ 50 ms: on the 80 km/h lane change the
    /// articulation angles stay within 1e-4 rad of a converged solution (tests/simulation.rs;
    /// measured 7.5e-9 rad).
    fn default() -> Self {
        Method::DormandPrince {
            rtol: 1e-6,
            atol: 1e-8,
            h_max: 0.05,
        }
    }
}

/// What drives the vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// Driver's road-wheel angle.
    pub steer: SteerInput,
    /// Longitudinal control.
    pub speed: SpeedController,
    /// Forward speed of every unit at t = 0 \[m/s\] (the combination starts straight).
    pub initial_speed: f64,
}

/// Run settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// End time \[s\].
    pub duration: f64,
    /// Output sample interval \[s\].
    pub output_interval: f64,
    /// Time stepper.
    pub method: Method,
    /// Articulation-angle magnitude that ends the run as a jackknife \[rad\].
    pub jackknife_limit: f64,
    /// Forward speed at which the run ends as stopped \[m/s\].
    pub stop_speed: f64,
    /// Road friction scale applied to every tyre's friction coefficient \[-\].
    pub friction_scale: f64,
}

impl Settings {
    /// Defaults for a run of `duration` s: samples every 10 ms, default method, jackknife at
    /// 90°, stop below 0.1 m/s, friction scale 1.
    pub fn new(duration: f64) -> Self {
        Settings {
            duration,
            output_interval: 0.01,
            method: Method::default(),
            jackknife_limit: std::f64::consts::FRAC_PI_2,
            stop_speed: 0.1,
            friction_scale: 1.0,
        }
    }
}

/// The right-hand side: the vehicle, its inputs and all working memory.
#[derive(Debug, Clone)]
pub struct Model {
    n: usize,
    dynamics: Dynamics,
    wheels: WheelForces,
    combination: Combination,
    steer_input: SteerInput,
    speed: SpeedController,
    friction_scale: f64,
    total_mass: f64,
    driven: Vec<bool>,
    n_driven: usize,
    /// Inputs are evaluated no later than this (the left limit at the next breakpoint).
    input_time_limit: f64,
    // Results of the last evaluation.
    pose: Pose,
    motion: Motion,
    loads: [UnitLoad; MAX_UNITS],
    steer: Vec<f64>,
    fz: Vec<f64>,
    demand: Vec<f64>,
    q: [f64; MAX_DOF],
    sdot: [f64; MAX_DOF],
    delta: f64,
    drive_force: f64,
    singular: bool,
}

impl Model {
    /// Right-hand side for a combination driven by `inputs`.
    pub fn new(combination: &Combination, inputs: &Inputs, friction_scale: f64) -> Self {
        let n = combination.n_units();
        let nw = combination.wheels.len();
        let driven: Vec<bool> = combination
            .wheels
            .iter()
            .map(|w| combination.axle_of(w).driven)
            .collect();
        Model {
            n,
            dynamics: Dynamics::of(combination),
            wheels: WheelForces::new(combination),
            steer_input: inputs.steer.clone(),
            speed: inputs.speed,
            friction_scale,
            total_mass: combination.total_mass(),
            n_driven: driven.iter().filter(|&&d| d).count(),
            driven,
            input_time_limit: f64::INFINITY,
            pose: Pose::default(),
            motion: Motion::default(),
            loads: [UnitLoad::default(); MAX_UNITS],
            steer: vec![0.0; nw],
            fz: combination.wheels.iter().map(|w| w.static_load).collect(),
            demand: vec![0.0; nw],
            q: [0.0; MAX_DOF],
            sdot: [0.0; MAX_DOF],
            delta: 0.0,
            drive_force: 0.0,
            singular: false,
            combination: combination.clone(),
        }
    }

    /// Length of the state vector, 2N + 5.
    pub fn state_len(&self) -> usize {
        2 * self.n + 5
    }

    /// Initial state: at the origin, heading along +x, straight, every unit at `speed`.
    pub fn initial_state(&self, speed: f64) -> Vec<f64> {
        let mut y = vec![0.0; self.state_len()];
        y[self.n + 2] = speed;
        y
    }

    /// The dynamics (masses, chain).
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// Wheel results of the last evaluation.
    pub fn wheels(&self) -> &WheelForces {
        &self.wheels
    }

    /// Unit resultants of the last evaluation.
    pub fn loads(&self) -> &[UnitLoad; MAX_UNITS] {
        &self.loads
    }

    fn speeds<'a>(&self, y: &'a [f64]) -> &'a [f64] {
        &y[self.n + 2..2 * self.n + 4]
    }
}

impl OdeSystem for Model {
    /// ẏ (model.md §4.7 and Eq. 3): pose → velocities → steer angles → tyre forces →
    /// generalised forces → Cholesky solve.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.n;
        let phi = &y[3..n + 2];
        let s = &y[n + 2..2 * n + 4];
        let chain = self.dynamics.chain();
        chain.pose(phi, &mut self.pose);
        chain.motion(&self.pose, s, &mut self.motion);

        // Left limit at a breakpoint: a step input switches only in the next segment.
        let t_in = if t >= self.input_time_limit {
            self.input_time_limit - 1e-9
        } else {
            t
        };
        self.delta = self.steer_input.angle(t_in);
        self.combination
            .steer_angles(self.delta, phi, &mut self.steer);
        let (force, integral_rate) = self.speed.demand(s[0], y[2 * n + 4], self.total_mass);
        self.drive_force = force;
        let per_wheel = if self.n_driven > 0 {
            force / self.n_driven as f64
        } else {
            0.0
        };
        for (d, &driven) in self.demand.iter_mut().zip(&self.driven) {
            *d = if driven { per_wheel } else { 0.0 };
        }
        self.wheels.evaluate(
            &self.pose,
            &self.motion,
            &self.steer,
            &self.fz,
            &self.demand,
            self.friction_scale,
            &mut self.loads,
        );
        self.dynamics
            .generalised_forces(&self.pose, &self.loads, &mut self.q);
        let q = self.q;
        self.singular = self
            .dynamics
            .accelerations(&self.pose, s, &self.motion, &q, &mut self.sdot)
            .is_err();

        let (sin, cos) = y[2].sin_cos();
        dydt[0] = s[0] * cos - s[1] * sin;
        dydt[1] = s[0] * sin + s[1] * cos;
        dydt[2] = s[2];
        dydt[3..n + 2].copy_from_slice(&s[3..]);
        if self.singular {
            dydt[n + 2..2 * n + 4].fill(f64::NAN);
        } else {
            dydt[n + 2..2 * n + 4].copy_from_slice(&self.sdot[..n + 2]);
        }
        dydt[2 * n + 4] = integral_rate;
    }
}

/// Records the output columns (see `docs/output-columns.md`).
struct Recorder {
    columns: Vec<Column>,
    scratch: Vec<f64>,
    row: Vec<f64>,
}

impl Recorder {
    fn new(c: &Combination, state_len: usize) -> Self {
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
            ] {
                cols.push((format!("wheel_{}_{q}", w.name), u));
            }
        }
        cols.push(("drive_force_n".into(), "N"));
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
            scratch: vec![0.0; state_len],
            row: Vec::new(),
        }
    }

    /// Evaluates the model at (t, y) and appends one row.
    fn record(&mut self, model: &mut Model, t: f64, y: &[f64]) {
        model.rhs(t, y, &mut self.scratch);
        let n = model.n;
        let s = model.speeds(y);
        let d = &model.dynamics;
        let mut acc: [Vec2; MAX_UNITS] = [[0.0; 2]; MAX_UNITS];
        d.com_accelerations(&model.pose, s, &model.sdot, &model.motion, &mut acc);
        let mut coupling = [[0.0; 2]; MAX_UNITS];
        d.coupling_forces(&acc, &model.loads, &mut coupling);
        let (sin0, cos0) = y[2].sin_cos();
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
        for w in &model.wheels.state {
            row.push(w.steer);
            row.push(w.forces.longitudinal);
            row.push(w.forces.lateral);
            row.push(w.fz);
            row.push(w.slip.slip_angle);
        }
        row.push(model.drive_force);
        row.push(d.kinetic_energy(&model.motion));
        for (c, &v) in self.columns.iter_mut().zip(row.iter()) {
            c.values.push(v);
        }
    }
}

/// Simulates `combination` driven by `inputs` for `settings.duration` seconds.
pub fn simulate(combination: &Combination, inputs: &Inputs, settings: &Settings) -> Trajectory {
    let mut model = Model::new(combination, inputs, settings.friction_scale);
    let y0 = model.initial_state(inputs.initial_speed);
    let len = model.state_len();
    let mut stepper: Box<dyn Stepper> = match settings.method {
        Method::Rk4 { h } => Box::new(Rk4::new(len, h)),
        Method::DormandPrince { rtol, atol, h_max } => {
            let mut dp = DormandPrince::new(len, rtol, atol);
            dp.h_max = h_max;
            Box::new(dp)
        }
    };
    run(&mut model, stepper.as_mut(), &y0, inputs, settings)
}

/// The stepping loop: steps onto input breakpoints, samples on a fixed grid from the dense
/// output, and locates stop events (jackknife, stop speed) on the dense output.
fn run(
    model: &mut Model,
    stepper: &mut dyn Stepper,
    y0: &[f64],
    inputs: &Inputs,
    settings: &Settings,
) -> Trajectory {
    let n = model.n;
    let end = settings.duration;
    let dt = settings.output_interval;
    let mut recorder = Recorder::new(&model.combination, y0.len());
    let mut breaks: Vec<f64> = inputs
        .steer
        .breakpoints()
        .into_iter()
        .filter(|&b| b > 0.0 && b < end)
        .collect();
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    let mut next_break = 0;

    let mut buf = vec![0.0; y0.len()];
    model.input_time_limit = breaks.first().copied().unwrap_or(f64::INFINITY);
    stepper.init(model, 0.0, y0);
    recorder.record(model, 0.0, y0);
    let mut k_sample = 1usize;
    let mut stop = StopReason::EndTime;
    let mut stop_time = end;

    // Event functions: positive while running.
    let event_value = |y: &[f64], which: usize| -> f64 {
        if which < n - 1 {
            settings.jackknife_limit - y[3 + which].abs()
        } else {
            y[n + 2] - settings.stop_speed
        }
    };
    while stepper.t() < end {
        let limit = breaks.get(next_break).copied().unwrap_or(end).min(end);
        model.input_time_limit = if limit < end { limit } else { f64::INFINITY };
        if let Err(e) = stepper.step(model, limit) {
            stop = StopReason::Diverged {
                reason: e.to_string(),
            };
            stop_time = match e {
                StepError::StepTooSmall { t, .. } | StepError::NonFinite { t } => t,
            };
            break;
        }
        let (t0, t1) = (stepper.t_prev(), stepper.t());
        if let Some(bad) = stepper
            .y()
            .iter()
            .position(|v| !v.is_finite() || v.abs() > 1e12)
        {
            stop = StopReason::Diverged {
                reason: format!("state component {bad} became non-finite or unbounded between t = {t0:.6} s and {t1:.6} s"),
            };
            stop_time = t1;
            break;
        }
        // Earliest event in this step.
        let mut first: Option<(f64, usize)> = None;
        for which in 0..n {
            let g1 = event_value(stepper.y(), which);
            if g1 >= 0.0 {
                continue;
            }
            stepper.dense(t0, &mut buf);
            let g0 = event_value(&buf, which);
            let te = if g0 <= 0.0 {
                t0
            } else {
                locate_root(t0, t1, g0, g1, 1e-9, |t| {
                    stepper.dense(t, &mut buf);
                    event_value(&buf, which)
                })
            };
            if first.is_none_or(|(t, _)| te < t) {
                first = Some((te, which));
            }
        }
        let t_upto = first.map_or(t1, |(te, _)| te);
        while (k_sample as f64) * dt <= t_upto + 1e-12 * end.max(1.0) {
            let ts = (k_sample as f64 * dt).min(end);
            stepper.dense(ts, &mut buf);
            recorder.record(model, ts, &buf);
            k_sample += 1;
        }
        if let Some((te, which)) = first {
            stepper.dense(te, &mut buf);
            recorder.record(model, te, &buf);
            stop = if which < n - 1 {
                StopReason::Jackknife {
                    hinge: which + 1,
                    limit: settings.jackknife_limit,
                }
            } else {
                StopReason::Stopped {
                    speed: settings.stop_speed,
                }
            };
            stop_time = te;
            break;
        }
        if t1 >= limit && limit < end {
            next_break += 1;
            model.input_time_limit = breaks.get(next_break).copied().unwrap_or(f64::INFINITY);
            stepper.restart(model);
        }
    }
    if matches!(stop, StopReason::EndTime) {
        let last = recorder.columns[0].values.last().copied().unwrap_or(0.0);
        if last < end - 1e-12 {
            recorder.record(model, end, stepper.y());
        }
    }
    Trajectory {
        columns: recorder.columns,
        stop,
        stop_time,
        n_rhs: stepper.n_rhs(),
    }
}
