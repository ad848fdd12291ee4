//! The simulated tilt table (NTC PBS 2008, static rollover threshold; ISO 16333's procedure):
//! the combination stands on a table tilted by θ about its long axis, and its roll bodies
//! and axles (the dynamic roll model of `roll.rs`) settle at each angle. The gravity the
//! table tilts acts as a steady lateral acceleration g sin θ with g cos θ normal to the table;
//! each axle's tyres and each coupling carry the lateral share of the load they carry
//! vertically (as in a steady turn, docs/validation.md C3). The table tilts until every axle
//! of the rearmost roll-coupled group but those the driver steers has lifted its upper wheels,
//! or no equilibrium is left (the group tips), or a body rolls past 30°; SRT = tan θ there.
//! The units ahead of that group (behind a drawbar or turntable, which carry no roll moment)
//! are held upright: the table measures the rearmost group alone, as the standard's does.
//!
//! The equilibrium at each angle is solved directly (Newton's method on the roll model's
//! accelerations with every rate zero), so the result depends on no tilting speed.

use nalgebra::{DMatrix, DVector};

use crate::chain::MAX_UNITS;
use crate::loads::{static_loads, UnitForces, UnitStatics};
use crate::roll::{DynamicRoll, RollInputs};
use crate::vehicle::{Combination, Steering};

/// Roll angle of a body at which the tilt ends whatever has lifted \[rad\] (the PBS tilt
/// test's 30°).
pub const ROLL_LIMIT: f64 = 0.5235987755982988;

/// The tilt table's result.
#[derive(Debug, Clone, PartialEq)]
pub struct TiltTable {
    /// Table angle at the end \[rad\].
    pub angle: f64,
    /// The static rollover threshold tan θ \[g\].
    pub srt_g: f64,
    /// Why the tilt ended, in words.
    pub criterion: String,
    /// First unit of the rearmost roll-coupled group.
    pub first_unit: usize,
    /// Each axle of the combination (global index order): the table angle at which its upper
    /// wheels lifted \[rad\], if they did.
    pub lift_angles: Vec<Option<f64>>,
    /// Roll angle of the rearmost body at the end \[rad\].
    pub roll: f64,
}

/// The roll equilibrium at one table angle: the bodies' roll angles, the axles' side
/// transfers.
#[derive(Clone)]
struct Equilibrium {
    phi: Vec<f64>,
    transfer: Vec<f64>,
}

/// The table and the combination standing on it.
struct Table<'a> {
    roll: DynamicRoll,
    loads: Vec<f64>,
    couplings: Vec<f64>,
    n: usize,
    /// The unknowns solved for (indices into bodies then axles): the rearmost group's. The
    /// groups ahead stand upright: their roll couples to the rearmost group through no joint
    /// (drawbars and turntables carry no roll moment), and on a real table they may be held
    /// or need not tilt at all; left free, a drawbar truck that tips first would end the
    /// table before the group it measures.
    active: Vec<usize>,
    /// Zero per axle: the table is smooth.
    level: Vec<f64>,
    c: &'a Combination,
}

impl Table<'_> {
    /// The roll accelerations (bodies, then axles) with every rate zero, at angle θ.
    fn residual(&self, theta: f64, phi: &[f64], transfer: &[f64], out: &mut [f64]) {
        let (s, co) = (libm::sin(theta), libm::cos(theta));
        let g = crate::loads::GRAVITY;
        let n = self.n;
        let mut units = [UnitForces::<f64>::default(); MAX_UNITS];
        for (i, u) in units.iter_mut().enumerate().take(n) {
            let front = self.couplings[i] * s;
            let rear = if i + 1 < n {
                -self.couplings[i + 1] * s
            } else {
                0.0
            };
            *u = UnitForces {
                acceleration: [0.0, g * s],
                front_coupling: [0.0, front],
                rear_coupling: [0.0, rear],
            };
        }
        let normal = [co; MAX_UNITS];
        let fy: Vec<f64> = self.loads.iter().map(|l| l * s).collect();
        let load: Vec<f64> = self.loads.iter().map(|l| l * co).collect();
        let inputs = RollInputs {
            units: &units[..n],
            normal: &normal[..n],
            axle_fy: &fy,
            axle_load: &load,
            road_roll: &self.level,
            road_roll_rate: &self.level,
        };
        let nb = self.roll.n_bodies();
        let mut state = vec![0.0; self.roll.n_states()];
        for (b, p) in phi.iter().enumerate() {
            state[2 * b] = *p;
        }
        let mut d_roll = vec![0.0; state.len()];
        let mut d_transfer = vec![0.0; transfer.len()];
        self.roll
            .rates(&state, transfer, &inputs, &mut d_roll, &mut d_transfer);
        for b in 0..nb {
            out[b] = d_roll[2 * b + 1];
        }
        out[nb..].copy_from_slice(&d_roll[2 * nb..]);
    }

    /// Newton's method from `start` on the active unknowns; `None` where it finds no
    /// equilibrium (the group tips).
    fn solve(&self, theta: f64, start: &Equilibrium) -> Option<Equilibrium> {
        let nb = self.roll.n_bodies();
        let m = nb + self.loads.len();
        let act = &self.active;
        // Unknowns scaled to order one: radians, and transfers per 10 kN.
        let scale = |i: usize| if i < nb { 1.0 } else { 1.0e4 };
        let mut full: Vec<f64> = start.phi.iter().chain(&start.transfer).copied().collect();
        let mut x: Vec<f64> = act.iter().map(|&i| full[i] / scale(i)).collect();
        let mut all = vec![0.0; m];
        let mut eval = |x: &[f64], out: &mut [f64]| {
            for (&i, v) in act.iter().zip(x) {
                full[i] = v * scale(i);
            }
            self.residual(theta, &full[..nb], &full[nb..], &mut all);
            for (o, &i) in out.iter_mut().zip(act) {
                *o = all[i];
            }
        };
        let n = act.len();
        let mut r = vec![0.0; n];
        let mut probe = vec![0.0; n];
        for _ in 0..50 {
            eval(&x, &mut r);
            let size = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            // The model is piecewise linear: a one-sided difference is exact within a piece.
            let mut jac = DMatrix::<f64>::zeros(n, n);
            for j in 0..n {
                let h = 1e-7 * x[j].abs().max(1e-3);
                let mut xp = x.clone();
                xp[j] += h;
                eval(&xp, &mut probe);
                for i in 0..n {
                    jac[(i, j)] = (probe[i] - r[i]) / h;
                }
            }
            if size < 1e-9 {
                // Only a stable equilibrium stands: every eigenvalue of the accelerations'
                // Jacobian negative (ω² > 0); past the tipping point the ones left are not.
                let stable = jac.complex_eigenvalues().iter().all(|l| l.re < 0.0);
                let mut eq = start.clone();
                for (&i, v) in act.iter().zip(&x) {
                    if i < nb {
                        eq.phi[i] = *v;
                    } else {
                        eq.transfer[i - nb] = v * scale(i);
                    }
                }
                let moved = eq
                    .phi
                    .iter()
                    .zip(&start.phi)
                    .any(|(a, b)| (a - b).abs() > 0.1);
                return (stable && !moved).then_some(eq);
            }
            let step = jac.lu().solve(&DVector::from_column_slice(&r))?;
            for (xi, d) in x.iter_mut().zip(step.iter()) {
                *xi -= d;
            }
            let body_limit = act.iter().zip(&x).any(|(&i, v)| i < nb && v.abs() > 1.0);
            if x.iter().any(|v| !v.is_finite()) || body_limit {
                return None;
            }
        }
        None
    }
}

/// Whether the vehicle file gives the dynamic roll data that have no physical default: every
/// axle's `unsprung_mass_kg` and `roll_damping_n_m_s_per_rad` (the rule by which the
/// assessment takes the tilt table's SRT; without them, the quasi-static estimate).
pub fn has_roll_data(c: &Combination) -> bool {
    c.spec
        .units
        .iter()
        .flat_map(|u| &u.axles)
        .all(|a| a.unsprung_mass_kg.is_some() && a.roll_damping_n_m_s_per_rad.is_some())
}

/// The tilt-table SRT of `c` (module docs), on its dynamic roll data.
pub fn tilt_table(c: &Combination) -> Result<TiltTable, String> {
    let statics: Vec<UnitStatics> = c.units.iter().map(UnitStatics::of).collect();
    let couplings = static_loads(&statics)
        .map_err(|e| e.message)?
        .coupling_loads;
    let loads: Vec<f64> = c
        .units
        .iter()
        .flat_map(|u| u.axles.iter().map(|a| a.static_load))
        .collect();
    let roll = DynamicRoll::new(c);
    let last_group = roll.group_of(roll.body_of(c.n_units() - 1));
    let nb = roll.n_bodies();
    let mut active: Vec<usize> = (0..nb)
        .filter(|&b| roll.group_of(b) == last_group)
        .collect();
    let mut k = 0;
    for (i, u) in c.units.iter().enumerate() {
        for _ in &u.axles {
            if roll.group_of(roll.body_of(i)) == last_group {
                active.push(nb + k);
            }
            k += 1;
        }
    }
    let table = Table {
        roll,
        loads,
        couplings,
        n: c.n_units(),
        active,
        level: vec![0.0; k],
        c,
    };
    let r = &table.roll;
    let first_unit = (0..c.n_units())
        .find(|&i| r.group_of(r.body_of(i)) == last_group)
        .unwrap_or(0);
    // The axles that count: the last group's, but the driver-steered ones.
    let mut counted = Vec::new();
    let mut k = 0;
    for (i, u) in c.units.iter().enumerate() {
        for a in &u.axles {
            if r.group_of(r.body_of(i)) == last_group
                && !matches!(a.steering, Steering::Driver { .. })
            {
                counted.push(k);
            }
            k += 1;
        }
    }
    let na = table.loads.len();
    let lifted = |e: &Equilibrium, theta: f64, k: usize| {
        e.transfer[k] >= 0.5 * table.loads[k] * libm::cos(theta) * (1.0 - 1e-12)
    };
    // The end: every counted axle lifted, no equilibrium, or the roll limit.
    let ended = |e: &Option<Equilibrium>, theta: f64| match e {
        None => true,
        Some(e) => {
            counted.iter().all(|&k| lifted(e, theta, k))
                || e.phi.iter().any(|p| p.abs() >= ROLL_LIMIT)
        }
    };
    let mut eq = Equilibrium {
        phi: vec![0.0; r.n_bodies()],
        transfer: vec![0.0; na],
    };
    let mut lift_angles: Vec<Option<f64>> = vec![None; na];
    let step = 0.25f64.to_radians();
    let mut theta = 0.0;
    loop {
        let next = theta + step;
        if next > 1.2 {
            return Err(format!(
                "{}: no rollover up to a table angle of {:.0}°",
                c.name,
                next.to_degrees()
            ));
        }
        let trial = table.solve(next, &eq);
        // Each axle that lifts in this step: its angle by bisection.
        if let Some(t) = &trial {
            for k in 0..na {
                if lift_angles[k].is_none() && lifted(t, next, k) {
                    let (mut lo, mut hi, mut from) = (theta, next, eq.clone());
                    for _ in 0..40 {
                        let mid = 0.5 * (lo + hi);
                        match table.solve(mid, &from) {
                            Some(e) if !lifted(&e, mid, k) => {
                                lo = mid;
                                from = e;
                            }
                            _ => hi = mid,
                        }
                    }
                    lift_angles[k] = Some(hi);
                }
            }
        }
        if ended(&trial, next) {
            // The end angle by bisection between the last standing angle and this one.
            let (mut lo, mut hi, mut from) = (theta, next, eq.clone());
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                let e = table.solve(mid, &from);
                if ended(&e, mid) {
                    hi = mid;
                } else {
                    lo = mid;
                    from = e.expect("standing");
                }
            }
            // Reported from the last standing equilibrium, just below the end angle: an axle
            // within 0.1 % of lifting there lifts at the end.
            let near =
                |k: usize| from.transfer[k] >= 0.5 * table.loads[k] * libm::cos(lo) * (1.0 - 1e-3);
            for &k in &counted {
                if lift_angles[k].is_none() && near(k) {
                    lift_angles[k] = Some(hi);
                }
            }
            let names = group_names(table.c, &table.roll, last_group);
            let criterion = if counted.iter().all(|&k| near(k)) {
                format!("every axle of {names} but the steer axles lifted its upper wheels")
            } else if from
                .phi
                .iter()
                .any(|p| p.abs() >= ROLL_LIMIT * (1.0 - 1e-3))
            {
                format!("a body rolled past {:.0}°", ROLL_LIMIT.to_degrees())
            } else {
                format!("{names} tipped before every axle lifted: no equilibrium past this angle")
            };
            let end = &from;
            return Ok(TiltTable {
                angle: hi,
                srt_g: libm::tan(hi),
                criterion,
                first_unit,
                lift_angles,
                roll: end.phi[table.roll.body_of(c.n_units() - 1)],
            });
        }
        eq = trial.expect("not ended");
        theta = next;
    }
}

/// Winkler's compliant-vehicle estimate of the SRT of the rearmost roll-coupled group \[g\]:
/// the rigid bound T/(2h) lowered by the lateral shift of the centre of mass that the
/// suspensions and tyres allow, SRT = (T/2)/(h + Δy_g), Δy_g being that shift per g of
/// lateral acceleration (linear, all wheels on the ground). The group is taken as one
/// sprung body on one equivalent axle: the suspensions' and tyres' roll stiffnesses summed,
/// roll centres, tracks and unsprung heights load- or mass-weighted. Exact for a group whose
/// axles all lift together on a level turn; on a group whose axles lift one by one the
/// table differs from it, and so does the table's cos θ ([`compliant_srt_on_table`]).
pub fn compliant_srt(c: &Combination) -> f64 {
    compliant_srt_on_table(c, 0.0)
}

/// [`compliant_srt`] as the tilt table at angle `theta` \[rad\] sees it: the normal loads and
/// gravity's roll moments are g cos θ, the lateral ones g sin θ, so the table is a level
/// turn at a_y/g = tan θ on suspensions and tyres 1/cos θ as stiff.
pub fn compliant_srt_on_table(c: &Combination, theta: f64) -> f64 {
    let scale = 1.0 / libm::cos(theta);
    let g = crate::loads::GRAVITY;
    let r = DynamicRoll::new(c);
    let last = r.group_of(r.body_of(c.n_units() - 1));
    let (mut m, mut mh, mut ms, mut msh, mut mu, mut muh) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut ks, mut kt, mut load, mut nz, mut nt) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, u) in c.units.iter().enumerate() {
        if r.group_of(r.body_of(i)) != last {
            continue;
        }
        let s = crate::roll::Sprung::of(u);
        m += u.mass;
        mh += u.mass * u.cog_height;
        ms += s.mass;
        msh += s.mass * s.height;
        for (k, a) in u.axles.iter().enumerate() {
            mu += a.roll.unsprung_mass;
            muh += a.roll.unsprung_mass * a.roll.unsprung_height;
            ks += a.roll_stiffness;
            kt += crate::roll::tyre_roll_stiffness(a, c.track(i, k));
            load += a.static_load;
            nz += a.static_load * a.roll_centre_height;
            nt += a.static_load * c.track(i, k);
        }
    }
    let (h, hs, hu, z, track) = (mh / m, msh / ms, muh / mu, nz / load, nt / load);
    let d = hs - z;
    // Per g: (K_s − m_s g d) φ_s − K_s φ_u = m_s g d; K_s φ_s − (K_s + K_t − G) φ_u =
    // −(m_s g z + m_u g h_u), G = m_s g z + m_u g h_u (roll.rs, at rest in the steady state).
    let gu = ms * g * z + mu * g * hu;
    let (ks, kt) = (ks * scale, kt * scale);
    let (a11, a12, b1) = (ks - ms * g * d, -ks, ms * g * d);
    let (a21, a22, b2) = (ks, -(ks + kt - gu), -gu);
    let det = a11 * a22 - a12 * a21;
    let phi_s = (b1 * a22 - a12 * b2) / det;
    let phi_u = (a11 * b2 - a21 * b1) / det;
    let shift = (ms * (z * phi_u + d * phi_s) + mu * hu * phi_u) / m;
    0.5 * track / (h + shift)
}

/// "dolly + semitrailer": the units of roll-coupled group `g`.
fn group_names(c: &Combination, r: &DynamicRoll, g: usize) -> String {
    (0..c.n_units())
        .filter(|&i| r.group_of(r.body_of(i)) == g)
        .map(|i| c.units[i].name.as_str())
        .collect::<Vec<_>>()
        .join(" + ")
}
