//! The right-hand side ẏ = f(t, y) (docs/model.md; the paper's Eq. 3) as its stages, each a
//! method over the model's working memory: pose and motion → steer angles → driver → hub
//! torques → loads and tyre forces → the rates of each part of the state. It allocates
//! nothing and is generic over the number type (`f64`, or dual numbers for the Jacobian).

use super::model::Model;
use super::settings::ANTI_WINDUP_TIME;
use crate::aero::add_drag;
use crate::chain::{cross, lift, zero, MAX_UNITS};
use crate::drive::{rolling_speed, spin_acceleration, BrakeLevel, Hub};
use crate::forces::{WheelForces, WheelInputs, LOW_SPEED};
use crate::integrate::OdeSystem;
use crate::loads::{LoadSolve, UnitForces};
use crate::powertrain::{engine_torque_for_output, locked_output, Phase};
use crate::roll::RollInputs;
use crate::scalar::Scalar;
use crate::vehicle::SelfSteering;
use crate::wheel_slip::{rolling_rate, HubBalance};

impl<T: Scalar> Model<T> {
    /// Gravity on every unit where it stands on the road (`road.rs`): its in-plane part per
    /// unit mass in the tractor frame, and its normal share.
    pub(super) fn road_gravity(&mut self, y: &[T]) {
        let (sin0, cos0) = y[2].sin_cos();
        let station = self.follower.as_ref().map(|_| y[self.layout.driver].re());
        // The axles in order along the combination (a rough road's roll under each).
        let mut k = 0;
        for i in 0..self.n {
            let com = self.pose.com[i];
            let (s, heading) = match (station, &self.follower) {
                (Some(s), Some(f)) => {
                    let s = s - self.road_offset[i];
                    (s, f.law.path.at(s).heading)
                }
                _ => ((y[0] + cos0 * com[0] - sin0 * com[1]).re(), 0.0),
            };
            let g = self.road.gravity(s);
            let (sr, cr) = libm::sincos(heading);
            let world = [g.along * cr - g.left * sr, g.along * sr + g.left * cr];
            self.gravity[i] = [
                cos0 * world[0] + sin0 * world[1],
                -sin0 * world[0] + cos0 * world[1],
            ];
            self.normal[i] = g.normal;
            if let Some(rough) = &self.road.roughness {
                let left = [-sr, cr];
                self.road_left[i] = [
                    cos0 * left[0] + sin0 * left[1],
                    -sin0 * left[0] + cos0 * left[1],
                ];
                let speed = y[self.n + 2].re();
                for a in &self.combination.units[i].axles {
                    let (phi, slope) = rough.roll_at(s + a.x);
                    self.road_roll[k] = phi;
                    self.road_roll_rate[k] = slope * speed;
                    k += 1;
                }
            }
        }
    }

    /// The road's tilt under every axle of a rough road (`roughness.rs`): its load N pushes
    /// it sideways by −N φ_r in the road plane, at the axle.
    fn road_roll_forces(&mut self) {
        let mut k = 0;
        for (i, unit) in self.combination.units.iter().enumerate() {
            for a in &unit.axles {
                let push = self.axle_load[k].max(T::of(0.0)) * (-self.road_roll[k]);
                let f = [self.road_left[i][0] * push, self.road_left[i][1] * push];
                let at = self.pose.point(i, [T::of(a.x), T::of(0.0)]);
                let l = &mut self.loads[i];
                l.force[0] += f[0];
                l.force[1] += f[1];
                l.moment += cross(at, f);
                self.road_push[k] = self.pose.to_unit(i, f)[1];
                k += 1;
            }
        }
    }

    /// The most torque the driven hubs together can pass to the road \[N·m\]: through open
    /// differentials every driven hub gets the same torque, so the least-loaded one sets it,
    /// r·Σ μ_x,peak(F_z)·F_z over its tyres, at the loads of the load states (static loads
    /// times the road's normal share without them).
    pub(super) fn traction_limit(&self, y: &[T]) -> f64 {
        let l = self.layout;
        let lagged = matches!(self.load_solve, LoadSolve::Lagged { .. });
        let mut least = f64::INFINITY;
        for hub in self.driveline.hubs.iter().filter(|h| h.driven) {
            let mut peak = 0.0;
            for &w in &hub.wheels[..hub.n_wheels] {
                let k = self.transfer.wheel_axle(w);
                let stat = self.transfer.static_load(k);
                let scale = if lagged {
                    y[l.load + k].re() / stat
                } else {
                    self.normal[hub.unit]
                };
                let fz = self.combination.wheels[w].static_load * scale;
                peak += self.wheels.peak_longitudinal(w, fz, self.friction[w]);
            }
            least = least.min(peak * hub.radius);
        }
        least * self.driveline.n_driven as f64
    }

    /// The load of `hub`'s axle over its static load \[-\], from the load states (the
    /// quasi-static normal share of its unit without them), as [`Self::traction_limit`] reads it.
    pub(super) fn axle_load_ratio(&self, y: &[T], hub: &Hub) -> f64 {
        let k = self.transfer.wheel_axle(hub.wheels[0]);
        if matches!(self.load_solve, LoadSolve::Lagged { .. }) {
            y[self.layout.load + k].re() / self.transfer.static_load(k)
        } else {
            self.normal[hub.unit]
        }
    }

    /// Mean spin speed of the driven hubs \[rad/s\] (the differentials' carrier).
    pub(super) fn driven_hub_speed(&self, y: &[T]) -> f64 {
        let l = self.layout;
        let (mut sum, mut n) = (0.0, 0.0);
        for (h, hub) in self.driveline.hubs.iter().enumerate() {
            if hub.driven {
                sum += y[l.spin + h].re();
                n += 1.0;
            }
        }
        sum / n
    }

    pub(super) fn speeds<'a>(&self, y: &'a [T]) -> &'a [T] {
        &y[self.n + 2..2 * self.n + 4]
    }

    /// Tyre forces for the current loads, then the accelerations and the quasi-static loads
    /// they imply (into `qs_load`, `qs_transfer`). `same_kinematics`: a later load pass of
    /// this evaluation, in which only the loads changed: the first pass's contacts, slips and
    /// factorised mass matrix are kept (the same numbers, computed once).
    fn forces_and_accelerations(&mut self, y: &[T], same_kinematics: bool) {
        let n = self.n;
        let l = self.layout;
        let s = &y[n + 2..2 * n + 4];
        self.transfer
            .wheel_loads(&self.axle_load, &self.axle_transfer, &mut self.fz);
        if self.quasi_static.is_some() {
            self.quasi_static_wheels(y);
        }
        let inputs = WheelInputs {
            steer: &self.steer,
            fz: &self.fz,
            rolling_speed: &self.rolling_speed,
            applied: self.applied.as_deref(),
            deflection: &y[l.deflection..l.load],
            friction: &self.friction,
            solved_contacts: self.quasi_static.as_ref().map(|qs| &qs.contacts[..]),
            same_kinematics,
        };
        self.wheels.evaluate(
            &self.pose,
            &self.motion,
            &inputs,
            &mut self.loads,
            &mut self.deflection_rate,
        );
        add_drag(&self.combination, &self.pose, &self.motion, &mut self.loads);
        let flat = self.flat;
        if !flat {
            for (i, unit) in self.combination.units.iter().enumerate() {
                let f = [
                    self.gravity[i][0] * unit.mass,
                    self.gravity[i][1] * unit.mass,
                ];
                let l = &mut self.loads[i];
                l.force[0] += f[0];
                l.force[1] += f[1];
                l.moment += cross(self.pose.com[i], f);
            }
            if self.road.roughness.is_some() {
                self.road_roll_forces();
            }
        }
        self.dynamics
            .generalised_forces(&self.pose, &self.loads, &mut self.q);
        self.singular = if self.quasi_static.is_some() {
            self.rolling_accelerations(s, same_kinematics)
        } else {
            if !same_kinematics {
                self.mass = self.dynamics.factor(&self.pose, s, &self.motion, &[]);
            }
            let q = self.q;
            self.mass.solve(&q, &mut self.sdot).is_err()
        };
        if matches!(self.load_solve, LoadSolve::Static) && self.roll_dynamics.is_none() {
            return;
        }
        self.dynamics
            .com_accelerations(&self.pose, s, &self.sdot, &self.motion, &mut self.acc);
        self.dynamics
            .coupling_forces(&self.acc, &self.loads, &mut self.coupling);
        for i in 0..n {
            let front = if i > 0 { self.coupling[i] } else { zero() };
            let rear = if i + 1 < n {
                [-self.coupling[i + 1][0], -self.coupling[i + 1][1]]
            } else {
                zero()
            };
            // In-plane gravity acts at the centre of gravity as the d'Alembert force does: the
            // loads see the acceleration less it.
            let acc = if flat {
                self.acc[i]
            } else {
                [
                    self.acc[i][0] - self.gravity[i][0],
                    self.acc[i][1] - self.gravity[i][1],
                ]
            };
            self.unit_forces[i] = UnitForces {
                acceleration: self.pose.to_unit(i, acc),
                front_coupling: self.pose.to_unit(i, front),
                rear_coupling: self.pose.to_unit(i, rear),
            };
        }
        // Mirror pairs are added first, so a mirrored manoeuvre gives the mirrored sums exactly.
        self.axle_fy.fill(T::of(0.0));
        for (w, pair) in self.wheels.state.chunks(2).enumerate() {
            let sum = pair
                .iter()
                .fold(T::of(0.0), |sum, st| sum + st.unit_lateral);
            self.axle_fy[self.transfer.wheel_axle(2 * w)] += sum;
        }
        if self.road.roughness.is_some() {
            for (f, push) in self.axle_fy.iter_mut().zip(&self.road_push) {
                *f += *push;
            }
        }
        self.transfer.quasi_static(
            &self.unit_forces[..n],
            &self.normal[..n],
            &self.axle_fy,
            &mut self.qs_load,
            &mut self.qs_transfer,
            &mut self.roll,
        );
        if let Some(r) = &self.roll_dynamics {
            // The side transfers are the roll states' (the tyres' deflections): the load
            // iteration and the lag leave them as they are. A group's roll angle is its
            // rearmost body's.
            self.qs_transfer.copy_from_slice(&y[l.transfer..l.castor]);
            for b in 0..r.n_bodies() {
                self.roll[r.group_of(b)] = r.body_roll(&y[l.roll..], b);
            }
        }
    }
}

impl<T: Scalar> Model<T> {
    /// Quasi-static wheels: the accelerations with every hub's spin inertia rolling with its
    /// contacts (`wheel_slip::rolling_rate`): (M + Σ m_h g_h g_hᵀ) ṡ = Q + Σ g_h m_h (a_h − c_h)
    /// − b, where Q holds the tyres' forces of the balance that took the hub's rolling
    /// acceleration as a_h; then each hub's a_h = g_hᵀ ṡ + c_h for the next pass. Whether the
    /// mass matrix was singular.
    fn rolling_accelerations(&mut self, s: &[T], same_kinematics: bool) -> bool {
        let qs = self.quasi_static.as_mut().expect("quasi-static wheels");
        let chain = self.dynamics.chain();
        let n = chain.n_dof();
        if !qs.kinematics_ready {
            // Once per evaluation: the state, and so g_h and c_h, is every pass's.
            let mut beta = [zero(); MAX_UNITS];
            chain.bias_accelerations(&self.pose, s, &self.motion, &mut beta);
            for (h, hub) in self.driveline.hubs.iter().enumerate() {
                let (added, c) =
                    rolling_rate(hub, &qs.contacts, chain, &self.pose, &self.motion, &beta);
                qs.inertia[h] = added;
                qs.bias[h] = c;
            }
            qs.kinematics_ready = true;
        }
        let mut q = self.q;
        for (h, added) in qs.inertia.iter().enumerate() {
            let push = (qs.acceleration[h] - qs.bias[h]) * added.mass;
            for a in 0..n {
                q[a] += added.g[a] * push;
            }
        }
        if !same_kinematics {
            self.mass = self
                .dynamics
                .factor(&self.pose, s, &self.motion, &qs.inertia);
        }
        let singular = self.mass.solve(&q, &mut self.sdot).is_err();
        for (h, added) in qs.inertia.iter().enumerate() {
            let mut a = qs.bias[h];
            for k in 0..n {
                a += added.g[k] * self.sdot[k];
            }
            qs.acceleration[h] = a;
        }
        singular
    }

    /// Quasi-static wheels: every hub's rolling speed from its torque balance at this
    /// evaluation's loads (`wheel_slip.rs`), into `rolling_speed`; the first hub that cannot
    /// balance into the workspace's `saturated`.
    fn quasi_static_wheels(&mut self, y: &[T]) {
        let l = self.layout;
        let inputs = WheelInputs {
            steer: &self.steer,
            fz: &self.fz,
            rolling_speed: &self.rolling_speed,
            applied: None,
            deflection: &y[l.deflection..l.load],
            friction: &self.friction,
            // What the contacts are formed from: the steer, the motion, the deflections.
            solved_contacts: None,
            same_kinematics: false,
        };
        let qs = self.quasi_static.as_mut().expect("quasi-static wheels");
        if !qs.kinematics_ready {
            for w in 0..self.wheels.len() {
                qs.contacts[w] = self
                    .wheels
                    .contact_slip(w, &self.pose, &self.motion, &inputs);
            }
        }
        qs.saturated = None;
        let pass = qs.pass.min(1);
        qs.pass += 1;
        for (h, hub) in self.driveline.hubs.iter().enumerate() {
            let (_, resist) = hub_load(hub, &self.wheels, &self.fz, self.hub_brake[h]);
            let balance = HubBalance {
                hub,
                drive: self.hub_drive[h],
                resist,
                inertia_torque: qs.acceleration[h] * (hub.inertia / hub.radius),
                slips: &qs.contacts,
                fz: &self.fz,
                friction: &self.friction,
            };
            let (v, saturated) = balance.solve(&self.wheels, &mut qs.warm[h][pass]);
            if saturated && qs.saturated.is_none() {
                qs.saturated = Some(h);
            }
            for &w in &hub.wheels[..hub.n_wheels] {
                self.rolling_speed[w] = v;
            }
        }
    }
}

impl OdeSystem for Model {
    /// A state that is not finite gives a non-finite rate without being evaluated: the
    /// integrator then ends the run as diverged before any driver or path code sees it.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        if y.iter().any(|v| !v.is_finite()) {
            dydt.fill(f64::NAN);
            return;
        }
        self.evaluate(t, y, dydt);
    }
}

impl<T: Scalar> Model<T> {
    /// ẏ (docs/model.md: state, forces, loads, drive; the paper's Eq. 3), stage by stage.
    /// The path follower works on the values only (a linearisation is of the vehicle under
    /// open-loop steer).
    pub fn evaluate(&mut self, t: f64, y: &[T], dydt: &mut [T]) {
        let t_in = self.input_time(t);
        self.pose_and_motion(y);
        self.steer_angles(t_in, y);
        self.path_driver(y);
        self.reversing_driver(t_in, y);
        let (force, mut integral_rate) = self.speed_demand(t_in, y);
        let clutch_share = self.clutch_share(t_in, y, force, &mut integral_rate);
        self.hub_torques(t, t_in, y, force, clutch_share);
        self.loads_and_tyre_forces(y);
        self.chain_rates(y, integral_rate, dydt);
        self.powertrain_rates(y, dydt);
        self.spin_rates(y, dydt);
        self.deflection_and_load_rates(y, dydt);
        self.castor_rates(y, dydt);
        self.driver_rates(y, dydt);
    }

    /// The time the inputs are read at: the left limit at a breakpoint, so that a step input
    /// switches only in the next segment \[s\].
    fn input_time(&self, t: f64) -> f64 {
        if t >= self.input_time_limit {
            self.input_time_limit - 1e-9
        } else {
            t
        }
    }

    /// Stage 1: the units' poses and velocities from φ and the generalised speeds
    /// (`chain.rs`), and gravity where each unit stands on the road.
    fn pose_and_motion(&mut self, y: &[T]) {
        let n = self.n;
        let phi = &y[3..n + 2];
        let s = &y[n + 2..2 * n + 4];
        let chain = self.dynamics.chain();
        chain.pose(phi, &mut self.pose);
        chain.motion(&self.pose, s, &mut self.motion);
        if !self.flat {
            self.road_gravity(y);
        }
    }

    /// Stage 2: the driver's road-wheel angle δ (from outside, the path follower's actuator,
    /// the reversing driver's or the steer input), the self-steering axles' angles, and every
    /// wheel's steer angle (the axles' steering laws; a wheel set from outside wins).
    fn steer_angles(&mut self, t_in: f64, y: &[T]) {
        let n = self.n;
        let l = self.layout;
        let phi = &y[3..n + 2];
        let s = &y[n + 2..2 * n + 4];
        self.delta = match (self.external.steer, &self.follower) {
            (Some(d), _) => T::of(d) + self.steer_offset,
            (None, Some(_)) => y[l.driver + 2],
            (None, None) if self.reverser.is_some() => y[l.driver + 2],
            (None, None) => self.steer_offset + self.steer_input.angle(t_in),
        };
        // Self-steering axles lock above their lock speed and whenever the combination backs.
        let locked = |law: &SelfSteering| s[0].re().abs() > law.lock_speed || s[0].re() < 0.0;
        for (k, (law, _)) in self.castors.iter().enumerate() {
            self.castor_angle[k] = if locked(law) {
                T::of(0.0)
            } else {
                y[l.castor + k]
            };
        }
        self.combination
            .steer_angles(self.delta, phi, &self.castor_angle, &mut self.steer);
        if self.external_wheel_steer {
            for (angle, set) in self.steer.iter_mut().zip(&self.external.wheel_steer) {
                if let Some(v) = set {
                    *angle = T::of(*v);
                }
            }
        }
    }

    /// Stage 3a: the path follower's command from the reference point's position and
    /// velocity (`driver/path.rs`).
    fn path_driver(&mut self, y: &[T]) {
        let l = self.layout;
        if let Some(f) = &self.follower {
            let rho = lift::<T>(f.point(&self.steer));
            let rho = self.pose.point(0, rho);
            let v = self.motion.point_velocity(&self.pose, 0, rho);
            let (rho, v) = ([rho[0].re(), rho[1].re()], [v[0].re(), v[1].re()]);
            let (sin, cos) = libm::sincos(y[2].re());
            let (x0, y0) = (y[0].re(), y[1].re());
            let world = [
                x0 + cos * rho[0] - sin * rho[1],
                y0 + sin * rho[0] + cos * rho[1],
            ];
            self.driver_point = world;
            let vw = [cos * v[0] - sin * v[1], sin * v[0] + cos * v[1]];
            let p = [world[0] - f.origin[0], world[1] - f.origin[1]];
            self.driver_out = f.law.command(
                p,
                vw,
                y[2].re(),
                y[l.driver].re(),
                y[l.driver + 1].re(),
                f.wheelbase,
                f.relative[0],
                f.relative[1],
            );
        }
    }

    /// Stage 3b: the reversing driver's command on the last unit's effective axle
    /// (`driver/reverse.rs`); forwards the steer input steers and the station waits.
    fn reversing_driver(&mut self, t_in: f64, y: &[T]) {
        let l = self.layout;
        if let Some((law, x, origin)) = &self.reverser {
            // The reversing driver on the last unit's effective axle.
            let last = self.n - 1;
            let rho = self.pose.point(last, [T::of(*x), T::of(0.0)]);
            let v = self.motion.point_velocity(&self.pose, last, rho);
            let (rho, v) = ([rho[0].re(), rho[1].re()], [v[0].re(), v[1].re()]);
            let (sin, cos) = libm::sincos(y[2].re());
            let world = [
                y[0].re() + cos * rho[0] - sin * rho[1],
                y[1].re() + sin * rho[0] + cos * rho[1],
            ];
            self.driver_point = world;
            let vw = [cos * v[0] - sin * v[1], sin * v[0] + cos * v[1]];
            let p = [world[0] - origin[0], world[1] - origin[1]];
            let mut phi = [0.0; MAX_UNITS];
            for (j, a) in phi.iter_mut().enumerate().take(last) {
                *a = y[3 + j].re();
            }
            let heading = y[2].re() + self.pose.psi[last].re();
            let mut out = law.command(p, vw, heading, &phi[..last], y[l.driver].re());
            if self.direction > 0.0 {
                // Forwards the steer input steers (through the actuator) and the station
                // waits: the reversing driver takes over at the next direction change.
                out.command = self.steer_input.angle(t_in);
                out.station_rate = 0.0;
            }
            self.driver_out = out;
        }
    }

    /// Stage 4a: the speed controller's force demand \[N\] and the rate of its integral
    /// (none once the brakes have released it).
    fn speed_demand(&mut self, t_in: f64, y: &[T]) -> (T, T) {
        let n = self.n;
        let l = self.layout;
        let s = &y[n + 2..2 * n + 4];
        // Torques on the hubs: the speed controller's traction or service braking, then the
        // brake applications.
        let (force, integral_rate) = if t_in >= self.release_time {
            (T::of(0.0), T::of(0.0))
        } else {
            let profiled = self
                .follower
                .as_ref()
                .and_then(|f| f.law.speed_profile.as_ref())
                .map(|p| {
                    let station = y[l.driver].re();
                    (p.at(station), p.acceleration(station))
                });
            self.speed
                .demand_towards(t_in, profiled, s[0], y[l.integral], self.total_mass)
        };
        self.drive_force = force;
        (force, integral_rate)
    }

    /// Stage 4b: with a powertrain, the clutch's torque through the gears shared by the driven
    /// hubs (slipping or open clutch); `Some(None)` while locked (solved with the spin
    /// equations), `None` without a powertrain. Unwinds the speed integral by what the
    /// powertrain cannot give.
    fn clutch_share(
        &mut self,
        t_in: f64,
        y: &[T],
        force: T,
        integral_rate: &mut T,
    ) -> Option<Option<f64>> {
        let l = self.layout;
        // With a powertrain, the clutch's torque through the gears, shared by the driven hubs
        // (slipping or open clutch); `None` while locked (solved with the spin equations).
        match &self.powertrain {
            None => None,
            Some(p) => {
                let gear = self.mode.gear;
                let (ratio, efficiency) = (p.ratio(gear), p.efficiency(gear));
                let hub = self.driven_hub_speed(y);
                let mut demand = force * (self.drive_radius / (efficiency * ratio));
                // Traction control on what reaches the hubs: a slipping clutch passes its
                // torque straight through; a closed one is capped below, after the engine's
                // inertia has taken its share.
                if let (Some(share), false) = (p.traction_share, self.mode.phase.clutch_closed()) {
                    let limit = share * self.traction_limit(y) / (efficiency * ratio);
                    demand = demand.min(T::of(limit));
                }
                self.flow = p.flow(self.mode, t_in, y[l.engine].re(), hub, demand.re());
                self.engine_torque = p.locked_torque(y[l.engine].re(), demand);
                // Anti-windup on the actuator, by back-calculation: what the powertrain cannot
                // give (full load, the traction limit, a clutch short of the demand, a shift)
                // unwinds the integral over ANTI_WINDUP_TIME — continuous in the state, where
                // freezing the integral would switch on and off at the limit.
                let asked = (force * (self.drive_radius / (efficiency * ratio))).re();
                let given = match self.mode.phase {
                    Phase::Locked => self.engine_torque.re(),
                    Phase::Unload { .. } | Phase::Engage { .. } => self.flow.clutch.unwrap_or(0.0),
                    Phase::Launch { .. } => self.flow.clutch.unwrap_or(0.0),
                    Phase::Shift { .. } => 0.0,
                };
                let short = asked.max(0.0) - given.max(0.0);
                if short > 0.0 && self.speed.ki > 0.0 {
                    let force_short = short * efficiency * ratio / self.drive_radius;
                    *integral_rate -=
                        T::of(force_short / (self.total_mass * self.speed.ki * ANTI_WINDUP_TIME));
                }
                Some(
                    self.flow
                        .clutch
                        .map(|c| c * efficiency * ratio / self.driveline.n_driven as f64),
                )
            }
        }
    }

    /// Stage 4c: every hub's drive and brake torque (the speed controller's share, the brake
    /// applications, the torques from outside, ABS's cap), its tyres' rolling speed, and with
    /// `longitudinal_forces = "applied"` the force each tyre puts on the road.
    fn hub_torques(
        &mut self,
        t: f64,
        t_in: f64,
        y: &[T],
        force: T,
        clutch_share: Option<Option<f64>>,
    ) {
        let n = self.n;
        let l = self.layout;
        let s = &y[n + 2..2 * n + 4];
        let dl = &self.driveline;
        for (h, hub) in dl.hubs.iter().enumerate() {
            // At F = 0 exactly both branches give 0; the traction side carries the derivative.
            // With negative drive allowed, a braking demand is drive torque of the other sign.
            let negative_drive = self.speed.negative_drive && self.powertrain.is_none();
            // A demand along the direction of travel is traction; against it, braking.
            let dir = self.direction;
            let traction = force * dir >= 0.0;
            self.hub_drive[h] = match clutch_share {
                Some(share) if hub.driven => T::of(share.unwrap_or(0.0)),
                Some(_) => T::of(0.0),
                None if (traction || negative_drive) && hub.driven => {
                    force * hub.radius / dl.n_driven as f64
                }
                None => T::of(0.0),
            };
            let mut brake = if !traction && !negative_drive && hub.braked && dl.braked_load > 0.0 {
                -force * dir * hub.radius * hub.static_load / dl.braked_load
            } else {
                T::of(0.0)
            };
            for (b, torque) in &self.brakes {
                let share = match (self.load_sensing, b.level) {
                    // The demand follows the hub's axle load of the moment (an EBS).
                    (true, BrakeLevel::Deceleration(_)) => self.axle_load_ratio(y, hub),
                    _ => 1.0,
                };
                brake += b.fraction(t_in) * torque[h] * share;
            }
            if let Some(tq) = self.external.drive_torque[h] {
                self.hub_drive[h] += T::of(tq);
            }
            if let Some(tq) = self.external.brake_torque[h] {
                brake += T::of(tq);
            }
            let brake = brake.min(T::of(hub.max_brake_torque));
            self.hub_brake_demand[h] = brake.re();
            self.hub_brake[h] = match &self.abs {
                Some(abs) => brake.min(T::of(abs.cap(h, t))),
                None => brake,
            };
            let rolling = rolling_speed(y[l.spin + h], hub.radius, self.direction);
            for &w in &hub.wheels[..hub.n_wheels] {
                self.rolling_speed[w] = rolling;
            }
            // Applied forces: the hub's net torque over its radius, shared by its tyres; the
            // resisting part (brake, rolling resistance on the static load) opposes the
            // towing unit's motion and fades out below LOW_SPEED (no stiction in this mode).
            if let Some(applied) = &mut self.applied {
                let fade = (s[0] / LOW_SPEED).max(T::of(-1.0)).min(T::of(1.0));
                let resist = self.hub_brake[h]
                    + T::of(hub.static_load * hub.rolling_resistance * hub.radius);
                let force = (self.hub_drive[h] - resist * fade) / hub.radius;
                let share = force / hub.n_wheels as f64;
                for &w in &hub.wheels[..hub.n_wheels] {
                    applied[w] = share;
                }
            }
        }
    }

    /// Stage 5: the axle loads (the lag states, corrected, or iterated to the quasi-static
    /// solution, `loads.rs`) with the tyre forces and accelerations they give.
    fn loads_and_tyre_forces(&mut self, y: &[T]) {
        let l = self.layout;
        // Loads: the lag states, or iterate to the quasi-static solution.
        match self.load_solve {
            LoadSolve::Static | LoadSolve::Iterated { .. } => {}
            LoadSolve::Lagged { .. } => {
                self.axle_load.copy_from_slice(&y[l.load..l.transfer]);
                self.axle_transfer.copy_from_slice(&y[l.transfer..l.castor]);
            }
        }
        if self.roll_dynamics.is_some() {
            self.axle_transfer.copy_from_slice(&y[l.transfer..l.castor]);
        }
        if let Some(qs) = &mut self.quasi_static {
            qs.start();
        }
        self.forces_and_accelerations(y, false);
        // The passes below change the loads alone.
        if let LoadSolve::Lagged { corrections, .. } = self.load_solve {
            for _ in 0..corrections {
                self.axle_load.copy_from_slice(&self.qs_load);
                self.axle_transfer.copy_from_slice(&self.qs_transfer);
                self.forces_and_accelerations(y, true);
            }
        }
        if let LoadSolve::Iterated { tolerance } = self.load_solve {
            for _ in 0..100 {
                let change = self
                    .qs_load
                    .iter()
                    .zip(&self.axle_load)
                    .chain(self.qs_transfer.iter().zip(&self.axle_transfer))
                    .fold(0.0f64, |m, (&a, &b)| m.max((a - b).re().abs()));
                if change <= tolerance {
                    break;
                }
                self.axle_load.copy_from_slice(&self.qs_load);
                self.axle_transfer.copy_from_slice(&self.qs_transfer);
                self.forces_and_accelerations(y, true);
            }
        }
    }

    /// Rates of the pose (Eq. 3's kinematics), of the generalised speeds (the accelerations;
    /// NaN where the mass matrix is singular) and of the speed controller's integral.
    fn chain_rates(&self, y: &[T], integral_rate: T, dydt: &mut [T]) {
        let n = self.n;
        let l = self.layout;
        let s = &y[n + 2..2 * n + 4];
        let (sin, cos) = y[2].sin_cos();
        dydt[0] = s[0] * cos - s[1] * sin;
        dydt[1] = s[0] * sin + s[1] * cos;
        dydt[2] = s[2];
        dydt[3..n + 2].copy_from_slice(&s[3..]);
        if self.singular {
            dydt[n + 2..2 * n + 4].fill(T::of(f64::NAN));
        } else {
            dydt[n + 2..2 * n + 4].copy_from_slice(&self.sdot[..n + 2]);
        }
        dydt[l.integral] = integral_rate;
    }

    /// Hub h's load b = r ΣF_x + T_resist (brake and rolling resistance) \[N·m\]
    /// ([`hub_load`]).
    fn hub_load(&self, h: usize) -> (T, T) {
        hub_load(
            &self.driveline.hubs[h],
            &self.wheels,
            &self.fz,
            self.hub_brake[h],
        )
    }

    /// The engine's rate and the driveline torque (`powertrain.rs`): with the clutch locked the
    /// engine's inertia joins the driven hubs (traction control capping the engine torque),
    /// otherwise the clutch passes its torque.
    fn powertrain_rates(&mut self, y: &[T], dydt: &mut [T]) {
        let l = self.layout;
        let (wheels, fz, hub_brake) = (&self.wheels, &self.fz, &self.hub_brake);
        let locked = self.mode.phase.clutch_closed();
        if let (Some(p), true) = (&self.powertrain, locked) {
            // The engine's inertia joins the driven hubs (powertrain.rs, locked_output).
            let gear = self.mode.gear;
            let hubs = &self.driveline.hubs;
            let (ratio, efficiency) = (p.ratio(gear), p.efficiency(gear));
            // The driven hubs as the closed-form solution takes them: (1/I_h, b_h).
            let driven = || {
                hubs.iter()
                    .enumerate()
                    .filter(|(_, h)| h.driven)
                    .map(|(h, hub)| {
                        let (fx, resist) = hub_load(hub, wheels, fz, hub_brake[h]);
                        (1.0 / hub.inertia, fx * hub.radius + resist * self.direction)
                    })
            };
            if let Some(share) = p.traction_share {
                // Traction control: no more on the hubs than the tyres can pass; the engine
                // may give that plus what its inertia takes.
                let limit = T::of(share * self.traction_limit(y));
                let cap = engine_torque_for_output(limit, ratio, efficiency, p.inertia, driven());
                if self.engine_torque > cap.re() && self.engine_torque.re() > 0.0 {
                    // What traction control keeps back unwinds the speed controller's
                    // integral, as the other limits do.
                    let short = (self.engine_torque - cap).re();
                    if self.speed.ki > 0.0 {
                        let force_short = short * efficiency * ratio / self.drive_radius;
                        dydt[l.integral] -= T::of(
                            force_short / (self.total_mass * self.speed.ki * ANTI_WINDUP_TIME),
                        );
                    }
                    self.engine_torque = cap;
                }
            }
            self.flow.engine = self.engine_torque.re();
            let (out, mean) =
                locked_output(self.engine_torque, ratio, efficiency, p.inertia, driven());
            self.driveline_torque = out;
            dydt[l.engine] = mean * p.ratio(gear);
            let share = out / self.driveline.n_driven as f64;
            for (h, _) in hubs.iter().enumerate().filter(|(_, h)| h.driven) {
                self.hub_drive[h] = share;
            }
        } else if let Some(p) = &self.powertrain {
            let clutch = self.flow.clutch.unwrap_or(0.0);
            let gear = self.mode.gear;
            self.driveline_torque = T::of(clutch * p.ratio(gear) * p.efficiency(gear));
            dydt[l.engine] = T::of((self.flow.engine - clutch) / p.inertia);
        }
    }

    /// Every hub's spin acceleration (`drive.rs`), the driven hubs with the locked engine's.
    fn spin_rates(&self, y: &[T], dydt: &mut [T]) {
        let l = self.layout;
        let locked = self.mode.phase.clutch_closed();
        for (h, hub) in self.driveline.hubs.iter().enumerate() {
            let (fx, resist) = self.hub_load(h);
            dydt[l.spin + h] = if self.applied.is_some() || self.quasi_static.is_some() {
                T::of(0.0)
            } else if locked && hub.driven && self.powertrain.is_some() {
                (self.hub_drive[h] - fx * hub.radius - resist * self.direction) / hub.inertia
            } else if let Some(held) = &self.held {
                // Model Exchange: at rest (held by its resisting torque) or turning, switched
                // at events (`discrete.rs`), so the rate is smooth between them.
                if held[h] {
                    T::of(0.0)
                } else {
                    (self.hub_drive[h] - fx * hub.radius - resist * self.direction) / hub.inertia
                }
            } else {
                spin_acceleration(
                    hub,
                    y[l.spin + h],
                    self.hub_drive[h],
                    resist,
                    fx,
                    self.direction,
                )
            };
        }
    }

    /// Whether hub `h` spins by [`spin_acceleration`]'s law (free of the locked driveline and
    /// of applied forces): only such a hub can be held at rest.
    pub(super) fn may_be_held(&self, h: usize) -> bool {
        let locked = self.mode.phase.clutch_closed();
        self.applied.is_none()
            && self.quasi_static.is_none()
            && !(locked && self.driveline.hubs[h].driven && self.powertrain.is_some())
    }

    /// Of the last evaluation, by how much hub `h`'s net torque along the direction of travel
    /// exceeds its resisting torque \[N·m\]: a hub at rest turns once this is positive
    /// ([`spin_acceleration`]).
    pub(super) fn hub_torque_margin(&self, h: usize) -> f64 {
        let hub = &self.driveline.hubs[h];
        let (fx, resist) = self.hub_load(h);
        ((self.hub_drive[h] - fx * hub.radius) * self.direction - resist).re()
    }

    /// The tyres' relaxation rates and the lagged loads' first-order rates (`loads.rs`).
    fn deflection_and_load_rates(&self, y: &[T], dydt: &mut [T]) {
        let l = self.layout;
        dydt[l.deflection..l.load].copy_from_slice(&self.deflection_rate);
        match self.load_solve {
            LoadSolve::Lagged { time_constant, .. } => {
                let na = self.transfer.n_axles();
                for k in 0..na {
                    dydt[l.load + k] = (self.qs_load[k] - y[l.load + k]) / time_constant;
                    dydt[l.transfer + k] =
                        (self.qs_transfer[k] - y[l.transfer + k]) / time_constant;
                }
            }
            _ => dydt[l.load..l.castor].fill(T::of(0.0)),
        }
        if let Some(r) = &self.roll_dynamics {
            let n = self.n;
            let inputs = RollInputs {
                units: &self.unit_forces[..n],
                normal: &self.normal[..n],
                axle_fy: &self.axle_fy,
                axle_load: &self.axle_load,
                road_roll: &self.road_roll,
                road_roll_rate: &self.road_roll_rate,
            };
            let (head, d_roll) = dydt.split_at_mut(l.roll);
            r.rates(
                &y[l.roll..],
                &y[l.transfer..l.castor],
                &inputs,
                d_roll,
                &mut head[l.transfer..l.castor],
            );
        }
    }

    /// Self-steering axles: d·δ̇ = Σ_w (M_z − t F_y − o F_x) − K δ, held at the lock and
    /// returned to centre above the lock speed.
    fn castor_rates(&self, y: &[T], dydt: &mut [T]) {
        let n = self.n;
        let l = self.layout;
        let s = &y[n + 2..2 * n + 4];
        // Self-steering axles: d·δ̇ = Σ_w (M_z − t F_y − o F_x) − K δ, held at the lock.
        for (k, (law, wheels)) in self.castors.iter().enumerate() {
            let delta = y[l.castor + k];
            let kingpin = |w: usize| {
                let f = &self.wheels.state[w].forces;
                f.aligning_moment
                    - f.lateral * law.trail
                    - f.longitudinal * self.wheels.lateral_offset(w)
            };
            // Mirror pairs first, then the spring: a mirrored run gives the negated sum exactly.
            let mut moment = T::of(0.0);
            for pair in wheels.chunks(2) {
                moment += pair.iter().fold(T::of(0.0), |m, &w| m + kingpin(w));
            }
            let rate = (moment - delta * law.stiffness) / law.damping;
            let at_lock = (delta >= law.lock && rate > 0.0) || (delta <= -law.lock && rate < 0.0);
            dydt[l.castor + k] = if s[0].re().abs() > law.lock_speed || s[0].re() < 0.0 {
                -delta / 0.1
            } else if at_lock {
                T::of(0.0)
            } else {
                rate
            };
        }
    }

    /// The drivers' states: station, ∫e and the actuator's road-wheel angle.
    fn driver_rates(&self, y: &[T], dydt: &mut [T]) {
        let l = self.layout;
        match (&self.follower, &self.reverser) {
            (Some(f), _) => {
                dydt[l.driver] = T::of(self.driver_out.station_rate);
                dydt[l.driver + 1] = T::of(self.driver_out.lateral_error);
                dydt[l.driver + 2] = T::of(
                    f.law
                        .actuator_rate(y[l.driver + 2].re(), self.driver_out.command),
                );
            }
            (None, Some((law, _, _))) => {
                dydt[l.driver] = T::of(self.driver_out.station_rate);
                dydt[l.driver + 1] = T::of(self.driver_out.lateral_error);
                dydt[l.driver + 2] =
                    T::of(law.actuator_rate(y[l.driver + 2].re(), self.driver_out.command));
            }
            (None, None) => dydt[l.driver..l.engine].fill(T::of(0.0)),
        }
    }
}

/// A hub's load b = r ΣF_x + T_resist (brake and rolling resistance) \[N·m\]: its tyres'
/// longitudinal force and its resisting torque under the brake torque `brake` and the tyres'
/// loads `fz`.
fn hub_load<T: Scalar>(hub: &Hub, wheels: &WheelForces<T>, fz: &[T], brake: T) -> (T, T) {
    let mut fx = T::of(0.0);
    let mut load = T::of(0.0);
    for &w in &hub.wheels[..hub.n_wheels] {
        fx += wheels.state[w].forces.longitudinal;
        load += fz[w];
    }
    let resist = brake + load * hub.rolling_resistance * hub.radius;
    (fx, resist)
}
