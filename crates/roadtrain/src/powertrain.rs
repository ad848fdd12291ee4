//! Engine, clutch, gearbox and final drive between the speed controller and the driven hubs
//! (`docs/model.md`, "Powertrain"), for a vehicle file with a `powertrain` table.
//!
//! **Engine**: full-load torque T_max(n) tabulated against speed (linear between points, the
//! first value below the first point, falling linearly to zero over 5 % above the last: the
//! governor's cut-off), inertia
//! I_e (engine, flywheel, clutch and gearbox input), drag torque T_d at closed throttle (the
//! engine brake). The speed controller's force demand F becomes an engine torque
//! T_e = F·r/(η G) within −T_d … T_max(n), G = i_gear·i_final, η = η_gear·η_final.
//!
//! **Traction control** (on unless the file sets `traction_control = false`): the torque that
//! reaches the driven hubs is limited to what the driven tyres can pass, a share (default
//! 0.95) of their realised peak longitudinal force μ_x,peak(F_z)·F_z at their present loads,
//! through the open differentials (the least-loaded driven hub sets it). With the clutch closed
//! the limit applies after the engine's inertia: the engine may give the limit plus what its
//! own inertia takes as the vehicle accelerates ([`engine_torque_for_output`]; in first gear
//! that inertia weighs as much as half the EMS). It is the effect of an ASR system holding the
//! tyres near their peak, as a torque limit: a feedback on wheel slip against a hub's own
//! inertia would be a stiff loop.
//!
//! **Phases** ([`Phase`]), switched between integrator steps at located events:
//! - *launch*: the clutch slips; its torque T_c rises linearly with time from 0 to its capacity
//!   over the engagement time, but never beyond what is asked or what the engine gives at its
//!   speed; a governor holds the engine at the launch speed. The clutch locks when the slip
//!   n_e − G·Ω̄ reaches zero (Ω̄ the mean speed of the driven hubs: open differentials);
//! - *locked*: n_e = G·Ω̄; the engine's inertia joins the driven hubs (I_e G² shared through
//!   the differentials, solved in closed form with the hubs' spin equations); above the upshift
//!   speed it shifts up, below the downshift speed down, and in the start gear below idle it
//!   slips again (launch without the ramp);
//! - *unload*: before a shift, an automated gearbox's torque reduction: the clutch opens under
//!   control, its torque ramping linearly from what it passed to zero over
//!   `torque_ramp_down_s`, while a governor keeps the engine at the old gear's speed (so the
//!   wheels' torque ramps however much the engine's inertia weighs through a low gear);
//! - *shift*: for the shift time no torque reaches the wheels (torque interruption); the
//!   engine is governed to the new gear's speed, and the clutch closes at the end with
//!   n_e = G_new·Ω̄ (the synchronisation is the engine's, and takes nothing from the vehicle);
//! - *engage*: the clutch closes in the new gear under control, its torque ramping linearly
//!   from zero to the demand over `torque_ramp_up_s` with the engine governed to the gear's
//!   speed, then *locked*. The ramps replace the step cut and step return of the torque, which
//!   rang the hub–tyre mode and the combination.

use crate::scalar::Scalar;
use crate::vehicle::spec::PowertrainSpec;

/// rad/s per rpm.
pub const RPM: f64 = std::f64::consts::PI / 30.0;

/// Speed range above the torque curve's last point over which the governor takes the torque
/// to zero, as a share of that speed \[-\] (a step to zero would make the engine chatter on
/// its cut-off).
pub const GOVERNOR_DROOP: f64 = 0.05;

/// Gain of the launch and shift governors \[1/s\]: the engine speed error decays at this rate
/// while the torque curve allows.
const GOVERNOR_GAIN: f64 = 10.0;

/// Gain of the governor that keeps the engine on the gear's speed while the clutch closes
/// after a shift \[1/s\]: the gear's speed rises with the accelerating hubs, and the engine
/// lags it by that rate over the gain (at 10 /s about 40 rpm at the lock-up in the EMS's
/// third gear; at 50 /s, a fifth of that).
const SYNC_GAIN: f64 = 50.0;

/// The resolved powertrain (speeds in rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct Powertrain {
    /// Full-load curve: (engine speed \[rad/s\], torque \[N·m\]).
    pub curve: Vec<(f64, f64)>,
    /// Idle speed \[rad/s\].
    pub idle: f64,
    /// Engine-side inertia \[kg·m²\].
    pub inertia: f64,
    /// Drag torque at closed throttle \[N·m\].
    pub drag: f64,
    /// Braking torque the shift governor may add to the drag to bring the engine down to the
    /// new gear's speed while the clutch is open (engine and countershaft brakes) \[N·m\].
    pub sync_torque: f64,
    /// Gear ratios, first gear first.
    pub ratios: Vec<f64>,
    /// Gear efficiencies.
    pub efficiencies: Vec<f64>,
    /// Final-drive ratio.
    pub final_ratio: f64,
    /// Final-drive efficiency.
    pub final_efficiency: f64,
    /// Clutch torque capacity \[N·m\].
    pub clutch_capacity: f64,
    /// Time the clutch takes from open to its capacity at launch \[s\].
    pub engagement: f64,
    /// Engine speed held while the clutch slips \[rad/s\].
    pub launch: f64,
    /// Upshift speed \[rad/s\].
    pub upshift: f64,
    /// Downshift speed \[rad/s\].
    pub downshift: f64,
    /// Shift time with no torque at the wheels \[s\].
    pub shift_time: f64,
    /// Torque ramp down before a shift \[s\].
    pub ramp_down: f64,
    /// Torque ramp up after a shift \[s\].
    pub ramp_up: f64,
    /// Gear to start from rest in (0-based).
    pub start_gear: usize,
    /// Traction control: the share of the driven tyres' peak force the drive may ask for
    /// (`None`: no traction control).
    pub traction_share: Option<f64>,
}

/// What the clutch and gearbox are doing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// The clutch slips; its capacity ramp started at `since` \[s\] (−∞: no ramp).
    Launch {
        /// Start of the engagement \[s\].
        since: f64,
    },
    /// The clutch is closed.
    Locked,
    /// The clutch opens under control, its torque ramping from `from` to zero at `until` \[s\];
    /// then a shift up (`up`) or down.
    Unload {
        /// End of the ramp, start of the shift \[s\].
        until: f64,
        /// Clutch torque at the ramp's start \[N·m\].
        from: f64,
        /// Whether the shift goes up.
        up: bool,
    },
    /// Torque interruption until `until` \[s\], then locked in the current gear.
    Shift {
        /// End of the shift \[s\].
        until: f64,
    },
    /// The clutch closes in a new gear from `since` \[s\], its torque ramping up to the demand.
    Engage {
        /// Start of the ramp \[s\].
        since: f64,
    },
}

impl Phase {
    /// Whether the clutch is closed: the engine turns with the driven hubs.
    pub fn clutch_closed(&self) -> bool {
        matches!(self, Phase::Locked)
    }
}

/// The powertrain's discrete state: the gear engaged (or being engaged) and the phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Gear (0-based).
    pub gear: usize,
    /// Phase.
    pub phase: Phase,
}

/// Torques of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Flow {
    /// Engine torque \[N·m\].
    pub engine: f64,
    /// Torque the clutch passes \[N·m\] (launch, shift), or `None` when locked (then the
    /// wheels' drive follows from the coupled solution).
    pub clutch: Option<f64>,
}

impl Powertrain {
    /// The resolved form of a checked `powertrain` table.
    pub fn of(s: &PowertrainSpec) -> Self {
        let n = s.gear_ratios.len();
        Powertrain {
            curve: s
                .torque_curve_rpm_n_m
                .iter()
                .map(|p| (p[0] * RPM, p[1]))
                .collect(),
            idle: s.idle_rpm * RPM,
            inertia: s.inertia_kg_m2,
            drag: s.drag_torque_n_m,
            sync_torque: s.shift_brake_torque_n_m.unwrap_or_else(|| {
                s.torque_curve_rpm_n_m
                    .iter()
                    .map(|p| p[1])
                    .fold(0.0, f64::max)
            }),
            ratios: s.gear_ratios.clone(),
            efficiencies: s
                .gear_efficiencies
                .clone()
                .unwrap_or_else(|| vec![DEFAULT_GEAR_EFFICIENCY; n]),
            final_ratio: s.final_drive_ratio,
            final_efficiency: s.final_drive_efficiency.unwrap_or(0.96),
            clutch_capacity: s.clutch_capacity_n_m,
            engagement: s.clutch_engagement_s,
            launch: s.launch_rpm * RPM,
            upshift: s.upshift_rpm * RPM,
            downshift: s.downshift_rpm * RPM,
            shift_time: s.shift_time_s,
            ramp_down: s.torque_ramp_down_s.unwrap_or(DEFAULT_RAMP_DOWN),
            ramp_up: s.torque_ramp_up_s.unwrap_or(DEFAULT_RAMP_UP),
            start_gear: s.start_gear.unwrap_or(1) - 1,
            traction_share: match s.traction_control {
                Some(false) => None,
                _ => Some(s.traction_control_share.unwrap_or(DEFAULT_TRACTION_SHARE)),
            },
        }
    }

    /// Full-load torque at engine speed `n` \[rad/s\].
    pub fn full_load(&self, n: f64) -> f64 {
        let c = &self.curve;
        let k = c.partition_point(|&(x, _)| x <= n);
        if k == 0 {
            c[0].1
        } else if k == c.len() {
            // The governor's droop: linear to zero over GOVERNOR_DROOP of the last speed.
            let (n1, t1) = c[k - 1];
            (t1 * (1.0 - (n - n1) / (GOVERNOR_DROOP * n1))).max(0.0)
        } else {
            let ((n0, t0), (n1, t1)) = (c[k - 1], c[k]);
            t0 + (t1 - t0) * (n - n0) / (n1 - n0)
        }
    }

    /// Overall ratio G in `gear`.
    pub fn ratio(&self, gear: usize) -> f64 {
        self.ratios[gear] * self.final_ratio
    }

    /// Overall efficiency η in `gear`.
    pub fn efficiency(&self, gear: usize) -> f64 {
        self.efficiencies[gear] * self.final_efficiency
    }

    /// The mode and engine speed \[rad/s\] to start in at hub speed `hub` \[rad/s\]: the lowest
    /// gear in which the engine turns no faster than the upshift speed, locked if it turns at
    /// least at idle there; otherwise launching in the start gear with the engine at the
    /// launch speed.
    pub fn initial(&self, hub: f64) -> (Mode, f64) {
        let gear = (self.start_gear..self.ratios.len())
            .find(|&g| self.ratio(g) * hub <= self.upshift)
            .unwrap_or(self.ratios.len() - 1);
        let n = self.ratio(gear) * hub;
        if n >= self.idle.max(self.downshift.min(self.launch)) {
            (
                Mode {
                    gear,
                    phase: Phase::Locked,
                },
                n,
            )
        } else {
            (
                Mode {
                    gear: self.start_gear,
                    phase: Phase::Launch { since: 0.0 },
                },
                self.launch,
            )
        }
    }

    /// Engine torque with the clutch locked for the demand `demand` \[N·m\] at engine speed
    /// `n` \[rad/s\]: the demand within the full-load curve, or the drag torque when the
    /// demand is negative (fuel cut; the service brakes take the rest).
    pub fn locked_torque<T: Scalar>(&self, n: f64, demand: T) -> T {
        if demand >= 0.0 {
            demand.min(T::of(self.full_load(n)))
        } else {
            T::of(-self.drag)
        }
    }

    /// Engine torque and clutch torque at time `t` \[s\] for engine speed `n` \[rad/s\], mean
    /// driven-hub speed `hub` \[rad/s\] and the controller's engine-torque demand `demand`
    /// \[N·m\] (module documentation).
    pub fn flow(&self, mode: Mode, t: f64, n: f64, hub: f64, demand: f64) -> Flow {
        let full = self.full_load(n);
        let governed_at = |gain: f64, target: f64, load: f64, brake: f64| {
            (load + self.inertia * gain * (target - n)).clamp(-self.drag - brake, full)
        };
        let governed =
            |target: f64, load: f64, brake: f64| governed_at(GOVERNOR_GAIN, target, load, brake);
        match mode.phase {
            Phase::Launch { since } => {
                let ramp = if self.engagement > 0.0 {
                    ((t - since) / self.engagement).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                // The slipping branch holds up to the lock-up event itself (no switch inside
                // the phase: the integrator then locates the event on a smooth solution).
                let clutch = (self.clutch_capacity * ramp)
                    .min(demand.max(0.0))
                    .min(self.full_load(self.launch));
                Flow {
                    engine: governed(self.launch, clutch, 0.0),
                    clutch: Some(clutch),
                }
            }
            Phase::Shift { .. } => Flow {
                engine: governed(self.ratio(mode.gear) * hub, 0.0, self.sync_torque),
                clutch: Some(0.0),
            },
            Phase::Unload { until, from, .. } => {
                let clutch = if self.ramp_down > 0.0 {
                    from * ((until - t) / self.ramp_down).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                Flow {
                    engine: governed(self.ratio(mode.gear) * hub, clutch, 0.0),
                    clutch: Some(clutch),
                }
            }
            Phase::Engage { since } => {
                let ramp = if self.ramp_up > 0.0 {
                    ((t - since) / self.ramp_up).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let clutch = (demand.max(0.0) * ramp).min(self.full_load(n));
                Flow {
                    engine: governed_at(SYNC_GAIN, self.ratio(mode.gear) * hub, clutch, 0.0),
                    clutch: Some(clutch),
                }
            }
            Phase::Locked => Flow {
                engine: self.locked_torque(n, demand),
                clutch: None,
            },
        }
    }

    /// The mode a shift up (`up`) or down starts in at time `t`: the torque ramp down, or the
    /// shift itself without one.
    fn unload(&self, mode: Mode, t: f64, up: bool, clutch: f64) -> Mode {
        if self.ramp_down > 0.0 {
            Mode {
                gear: mode.gear,
                phase: Phase::Unload {
                    until: t + self.ramp_down,
                    from: clutch.max(0.0),
                    up,
                },
            }
        } else {
            Mode {
                gear: if up { mode.gear + 1 } else { mode.gear - 1 },
                phase: Phase::Shift {
                    until: t + self.shift_time,
                },
            }
        }
    }

    /// Values of the events that end `mode` at time `t`: each crosses zero from above where its
    /// switch happens (module documentation).
    /// With `held`, the gearbox stays in the start gear (no upshift: a driver holding first
    /// gear on a climb).
    pub fn events(&self, mode: Mode, t: f64, n: f64, hub: f64, held: bool) -> [f64; 3] {
        let off = f64::INFINITY;
        match mode.phase {
            Phase::Launch { .. } => [n - self.ratio(mode.gear) * hub, off, off],
            Phase::Shift { until } | Phase::Unload { until, .. } => [until - t, off, off],
            Phase::Locked | Phase::Engage { .. } => {
                let up = if mode.gear + 1 < self.ratios.len() && !held {
                    self.upshift - n
                } else {
                    off
                };
                let down = if mode.gear > self.start_gear {
                    n - self.downshift
                } else {
                    n - self.idle
                };
                let engaged = match mode.phase {
                    Phase::Engage { since } => since + self.ramp_up - t,
                    _ => off,
                };
                [up, down, engaged]
            }
        }
    }

    /// The mode after event `which` of [`Powertrain::events`] at time `t`, driven hubs at
    /// `hub` \[rad/s\], the clutch passing `clutch` \[N·m\] (where a shift's torque ramp
    /// starts from). At the end of a shift the clutch closes in the gear the speed now asks
    /// for (the one shifted to, unless the engine would turn below idle or above the upshift
    /// speed in it: then the lowest gear not above the upshift speed), or slips in the start
    /// gear below idle.
    pub fn switch(&self, mode: Mode, which: usize, t: f64, hub: f64, clutch: f64) -> Mode {
        match (mode.phase, which) {
            (Phase::Launch { .. }, _) => Mode {
                gear: mode.gear,
                phase: Phase::Locked,
            },
            (Phase::Shift { .. }, _) => {
                // The gear shifted to, unless the engine would turn below idle or above the
                // upshift speed in it: a speed between idle and the downshift speed stays in
                // it (the downshift event fires once the speed falls through that speed from
                // above), so that an upshift whose drive tyres' slip collapsed in the shift
                // does not hunt straight back.
                let n = self.ratio(mode.gear) * hub;
                let gear = if n < self.idle || n > self.upshift {
                    (self.start_gear..self.ratios.len())
                        .find(|&g| self.ratio(g) * hub <= self.upshift)
                        .unwrap_or(self.ratios.len() - 1)
                } else {
                    mode.gear
                };
                let phase = if gear == self.start_gear && self.ratio(gear) * hub < self.idle {
                    Phase::Launch {
                        since: f64::NEG_INFINITY,
                    }
                } else if self.ramp_up > 0.0 {
                    Phase::Engage { since: t }
                } else {
                    Phase::Locked
                };
                Mode { gear, phase }
            }
            (Phase::Unload { up, .. }, _) => Mode {
                gear: if up { mode.gear + 1 } else { mode.gear - 1 },
                phase: Phase::Shift {
                    until: t + self.shift_time,
                },
            },
            (Phase::Engage { .. }, 2) => Mode {
                gear: mode.gear,
                phase: Phase::Locked,
            },
            (Phase::Locked | Phase::Engage { .. }, 0) => self.unload(mode, t, true, clutch),
            (Phase::Locked | Phase::Engage { .. }, _) if mode.gear > self.start_gear => {
                self.unload(mode, t, false, clutch)
            }
            (Phase::Locked | Phase::Engage { .. }, _) => Mode {
                gear: mode.gear,
                phase: Phase::Launch {
                    since: f64::NEG_INFINITY,
                },
            },
        }
    }
}

/// Share of the driven tyres' peak force that traction control lets the engine ask for when
/// the file does not say \[-\]: just below the peak, so the tyres stay on the rising side of
/// their force–slip curve.
pub const DEFAULT_TRACTION_SHARE: f64 = 0.95;

/// Torque ramp down before a shift when the file gives none \[s\]: an automated truck
/// gearbox's torque reduction takes a few tenths of a second [?: typical, no OEM data];
/// docs/model.md gives the 100 m time for 0.1 … 0.2 s.
pub const DEFAULT_RAMP_DOWN: f64 = 0.15;

/// Torque ramp up after a shift when the file gives none \[s\] (as the ramp down).
pub const DEFAULT_RAMP_UP: f64 = 0.25;

/// The engine torque with the clutch closed that puts `out` \[N·m\] on the driven hubs
/// together, the inverse of [`locked_output`]: T_e = out/(ηG) + I_e G ā with the hubs' mean
/// acceleration ā = (out S1/n − S2)/n that `out` gives them (same arguments). Traction control
/// caps the engine at it, so that its limit holds for what reaches the hubs, after the engine's
/// inertia has taken its share.
pub fn engine_torque_for_output<T: Scalar>(
    out: T,
    ratio: f64,
    efficiency: f64,
    engine_inertia: f64,
    hubs: impl Iterator<Item = (f64, T)>,
) -> T {
    let (mut s1, mut s2, mut n) = (0.0, T::of(0.0), 0.0);
    for (inv, b) in hubs {
        s1 += inv;
        s2 += b * inv;
        n += 1.0;
    }
    let mean = (out * (s1 / n) - s2) / n;
    out / (efficiency * ratio) + mean * (engine_inertia * ratio)
}

/// Gear efficiency when the file gives none \[-\].
pub const DEFAULT_GEAR_EFFICIENCY: f64 = 0.98;

/// The coupled spin accelerations of the driven hubs with the clutch locked: hub h obeys
/// I_h Ω̇_h = T_out/n − b_h, with T_out = η G (T_e − I_e G ā), ā the mean of the Ω̇_h (open
/// differentials share T_out equally; the engine turns at G times the hubs' mean speed).
/// `inv_inertia` holds 1/I_h and `load` the b_h = r F_x + T_resist \[N·m\] of the driven hubs.
/// Returns (T_out \[N·m\], ā \[rad/s²\]).
pub fn locked_output<T: Scalar>(
    engine_torque: T,
    ratio: f64,
    efficiency: f64,
    engine_inertia: f64,
    hubs: impl Iterator<Item = (f64, T)>,
) -> (T, T) {
    let (mut s1, mut s2, mut n) = (0.0, T::of(0.0), 0.0);
    for (inv, b) in hubs {
        s1 += inv;
        s2 += b * inv;
        n += 1.0;
    }
    // ā n = T_out S1/n − S2 and T_out = ηG T_e − ηG² I_e ā.
    let eg = efficiency * ratio;
    let mean = (engine_torque * (eg * s1 / n) - s2) / (n + eg * ratio * engine_inertia * s1 / n);
    ((engine_torque - mean * (engine_inertia * ratio)) * eg, mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two equal hubs: the coupled solution is the rigid one, (ηG T_e − 2b)/(2I + ηG² I_e) for
    /// the hubs' mean acceleration.
    #[test]
    fn locked_output_is_the_rigid_drivetrain() {
        let (te, g, eta, ie, ih, b) = (2000.0, 40.0, 0.95, 3.0, 20.0, 3000.0);
        let (out, a): (f64, f64) =
            locked_output(te, g, eta, ie, [(1.0 / ih, b), (1.0 / ih, b)].into_iter());
        let rigid = (eta * g * te - 2.0 * b) / (2.0 * ih + eta * g * g * ie);
        assert!((a - rigid).abs() < 1e-12 * rigid.abs());
        // Each hub's own balance holds with half the output torque.
        assert!((ih * a - (out / 2.0 - b)).abs() < 1e-9);
    }
}
