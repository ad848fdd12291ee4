//! The reversing driver (docs/driver.md, Reversing): backs a combination along a path with
//! the last unit's effective axle as the reference point, by an LQ law on the
//! linearised reversing kinematics (the approach of Ljungqvist et al. 2019 for a truck,
//! dolly and semitrailer, here for any chain of `kinematics.rs`).
//!
//! Controller state, in the path's Frenet frame at the reference point P's foot s:
//! x = (e, θ̃, φ_1 … φ_{N−1}) with e the lateral error of P (left of the direction of travel
//! positive) and θ̃ = ψ_{N−1} + π − ψ_path the heading error of P's direction of travel. Per
//! metre travelled by P, with the towing unit on curvature κ_0 and the kinematic chain's
//! rates at v_0 = −1:
//!
//! de/ds = sin θ̃, dθ̃/ds = ψ̇_{N−1}/|v_{N−1}| − κ_p cos θ̃/(1 − κ_p e),
//! dφ_j/ds = (ψ̇_{j−1} − ψ̇_j)/|v_{N−1}|.
//!
//! Its equilibrium on a path of curvature κ_p is the steady reversing turn with the last
//! unit on curvature −κ_p (its forward sense is against the travel). Linearised there, the
//! system is discretised over Δs = 0.1 m and the discrete Riccati equation solved for
//! Q = diag(1/e_s², 1/θ_s², 1/φ_s², …)·Δs and R = Δs/κ_s² (Bryson's rule on the scales
//! below); the gain K is designed on a grid of path curvatures and interpolated. The path's
//! curvature κ_p is its heading change over ±2 m (a drawn path's local curvature is noise).
//! The command is κ_0 = κ_0,steady(κ_p) − K (x − x_steady), turned into the road-wheel angle
//! δ = atan(L κ_0) within the lock; the actuator follows as the forward driver's does.
//! Distance, not time, is the independent variable: the gains hold at any reversing speed
//! at which the chain rolls without slip.

use nalgebra::DMatrix;

use super::follow::DriverOutput;
use super::path::{wrap, Path};
use crate::chain::{Vec2, MAX_UNITS};
use crate::kinematics::KinematicChain;

/// Most controller states: the lateral and heading errors and N−1 articulation angles.
pub const MAX_STATES: usize = MAX_UNITS + 1;

/// Curvatures of the gain grid, from −κ_max to κ_max.
const GRID: usize = 21;

/// Distance step of the discretised design \[m\].
const DESIGN_STEP: f64 = 0.1;

/// Half-window over which the path's curvature is taken for the feed-forward and the gain
/// schedule \[m\]: the heading change across ±2 m over 4 m. A drawn path's curvature from
/// three neighbouring points 0.25 m apart, rounded to millimetres, is noisier than the
/// curvature itself (±0.06 1/m), and the steady turn would follow the noise.
pub const CURVATURE_WINDOW: f64 = 2.0;

/// The path's curvature at `s` averaged over ±[`CURVATURE_WINDOW`] \[1/m\].
fn curvature_at(path: &Path, s: f64) -> f64 {
    let w = CURVATURE_WINDOW;
    wrap(path.at(s + w).heading - path.at(s - w).heading) / (2.0 * w)
}

/// The reversing driver's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Reverser {
    /// The path of the reference point in its direction of travel, in a frame whose origin is
    /// the reference point at t = 0 with +X the towing unit's initial heading: a combination
    /// that starts straight backs along −X, so the path starts there heading along −X.
    pub path: Path,
    /// Lateral-error scale e_s \[m\] (default 0.1).
    pub lateral_scale: f64,
    /// Heading-error scale θ_s \[rad\] (default 0.2).
    pub heading_scale: f64,
    /// Articulation-error scale φ_s \[rad\] (default 0.2).
    pub articulation_scale: f64,
    /// Towing-unit curvature scale κ_s \[1/m\] (default 0.05).
    pub curvature_scale: f64,
    /// Steering lock, road-wheel angle of the kinematic bicycle \[rad\] (default 45°).
    pub max_angle: f64,
    /// Largest steering rate \[rad/s\] (default 0.5).
    pub max_rate: f64,
    /// Actuator time constant \[s\] (default 0.05).
    pub time_constant: f64,
    /// Projection gain k_s \[1/s\] of the station state (default 5).
    pub projection_gain: f64,
}

impl Reverser {
    /// A reversing driver on `path` with the default scales and limits.
    pub fn new(path: Path) -> Self {
        Reverser {
            path,
            lateral_scale: 0.1,
            heading_scale: 0.2,
            articulation_scale: 0.2,
            curvature_scale: 0.05,
            max_angle: 45f64.to_radians(),
            max_rate: 0.5,
            time_constant: 0.05,
            projection_gain: 5.0,
        }
    }

    /// The mirror-image manoeuvre.
    pub fn mirrored(&self) -> Self {
        Reverser {
            path: self.path.mirrored(),
            ..self.clone()
        }
    }
}

/// The reversing driver resolved against a kinematic chain: gains designed, path checked.
#[derive(Debug, Clone, PartialEq)]
pub struct ReverseLaw {
    /// The parameters.
    pub reverser: Reverser,
    /// The chain it was designed on.
    pub chain: KinematicChain,
    /// Jackknife limits of each hinge at the lock \[rad\].
    pub limits: [f64; MAX_UNITS],
    /// Tightest path curvature the last unit can hold reversing, within [`MARGIN`] of the
    /// lock and of the jackknife limits \[1/m\].
    pub max_curvature: f64,
    gains: [[f64; MAX_STATES]; GRID],
}

/// The reversing system's rates per metre travelled by the reference point: see the module
/// documentation. `x` = (e, θ̃, φ…), `kappa0` the towing unit's curvature, `kappa_p` the
/// path's.
fn rates_along(
    chain: &KinematicChain,
    x: &[f64],
    kappa0: f64,
    kappa_p: f64,
    dx: &mut [f64; MAX_STATES],
) {
    let n = chain.n_units();
    let (mut yaw, mut speed) = ([0.0; MAX_UNITS], [0.0; MAX_UNITS]);
    chain.rates(-1.0, kappa0, &x[2..n + 1], &mut yaw, &mut speed);
    let a = speed[n - 1].abs().max(1e-9);
    let (e, th) = (x[0], x[1]);
    dx[0] = libm::sin(th);
    dx[1] = yaw[n - 1] / a - kappa_p * libm::cos(th) / (1.0 - kappa_p * e);
    for j in 1..n {
        dx[1 + j] = (yaw[j - 1] - yaw[j]) / a;
    }
}

impl ReverseLaw {
    /// Designs the law for `chain`.
    ///
    /// # Errors
    /// If the path asks for a steady turn tighter than the last unit can hold reversing at
    /// full lock (it would pass the jackknife limit), naming the station.
    pub fn new(chain: KinematicChain, reverser: &Reverser) -> Result<Self, String> {
        let k_lock = libm::tan(reverser.max_angle) / chain.wheelbase;
        let limits = chain.jackknife_limits(reverser.max_angle);
        let max_curvature = max_curvature(&chain, k_lock, &limits);
        let path = &reverser.path;
        let mut s = 0.0;
        while s <= path.length() {
            let k = curvature_at(path, s);
            if k.abs() > max_curvature {
                return Err(format!(
                    "reversing path infeasible at s = {s:.1} m: it turns on a radius of {:.1} m; backwards the last unit holds no less than {:.1} m with {:.0} % of the lock ({:.1}°) and of the jackknife limits",
                    1.0 / k.abs(),
                    1.0 / max_curvature,
                    MARGIN * 100.0,
                    reverser.max_angle.to_degrees()
                ));
            }
            s += 0.5;
        }
        let mut gains = [[0.0; MAX_STATES]; GRID];
        for (g, gain) in gains.iter_mut().enumerate() {
            let kp = max_curvature * (2.0 * g as f64 / (GRID - 1) as f64 - 1.0);
            *gain = design(&chain, kp, reverser)?;
        }
        Ok(ReverseLaw {
            reverser: reverser.clone(),
            chain,
            limits,
            max_curvature,
            gains,
        })
    }

    /// Time for the reference point to back along the whole path with the towing unit held
    /// at `speed` \[m/s\] \[s\]: in the steady turn on each stretch every unit yaws at the same
    /// rate, so the last unit is slower than the towing unit by κ_0/κ_{N−1} (the steady turn
    /// of `kinematics.rs`); dt = ds (κ_{N−1}/κ_0)/speed, summed every 0.1 m.
    pub fn duration(&self, speed: f64) -> f64 {
        let path = &self.reverser.path;
        let steps = (path.length() / 0.1).ceil() as usize;
        let ds = path.length() / steps as f64;
        let mut phi = [0.0; MAX_UNITS];
        let mut t = 0.0;
        for k in 0..steps {
            let s = (k as f64 + 0.5) * ds;
            let kappa = -curvature_at(path, s).clamp(-self.max_curvature, self.max_curvature);
            let ratio = match self.chain.steady_for_last(kappa, &mut phi) {
                Some(k0) if kappa != 0.0 => kappa / k0,
                _ => 1.0,
            };
            t += ratio * ds;
        }
        t / speed
    }

    /// The gain at path curvature `kappa_p`, interpolated on the grid.
    pub fn gain(&self, kappa_p: f64) -> [f64; MAX_STATES] {
        let m = self.max_curvature;
        if m <= 0.0 {
            return self.gains[GRID / 2];
        }
        let x = ((kappa_p / m + 1.0) * 0.5 * (GRID - 1) as f64).clamp(0.0, (GRID - 1) as f64);
        let k = (x.floor() as usize).min(GRID - 2);
        let f = x - k as f64;
        let mut out = [0.0; MAX_STATES];
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.gains[k][i] + f * (self.gains[k + 1][i] - self.gains[k][i]);
        }
        out
    }

    /// The control law. `p`, `v`: position (in the path's frame) and velocity of the
    /// reference point; `heading`: the last unit's heading in that frame; `phi`: the
    /// articulation angles; `s`: the station state.
    pub fn command(&self, p: Vec2, v: Vec2, heading: f64, phi: &[f64], s: f64) -> DriverOutput {
        let r = &self.reverser;
        let q = r.path.at(s);
        let (c, sn) = (libm::cos(q.heading), libm::sin(q.heading));
        let (dx, dy) = (p[0] - q.x, p[1] - q.y);
        let along = dx * c + dy * sn;
        let e = -dx * sn + dy * c;
        let station_rate =
            (v[0] * c + v[1] * sn + r.projection_gain * along) / (1.0 - q.curvature * e).max(0.1);
        let theta = wrap(heading + std::f64::consts::PI - q.heading);
        let n = self.chain.n_units();
        let mut nominal = [0.0; MAX_UNITS];
        let kp = curvature_at(&r.path, s).clamp(-self.max_curvature, self.max_curvature);
        let k0 = self.chain.steady_for_last(-kp, &mut nominal).unwrap_or(0.0);
        let gain = self.gain(kp);
        let mut u = k0 - gain[0] * e - gain[1] * theta;
        for j in 1..n {
            u -= gain[1 + j] * (phi[j - 1] - nominal[j - 1]);
        }
        let delta = libm::atan(self.chain.wheelbase * u);
        DriverOutput {
            command: delta.clamp(-r.max_angle, r.max_angle),
            station_rate,
            lateral_error: e,
        }
    }

    /// Rate of the actual road-wheel angle `delta` towards the command \[rad/s\].
    pub fn actuator_rate(&self, delta: f64, command: f64) -> f64 {
        let r = &self.reverser;
        ((command - delta) / r.time_constant).clamp(-r.max_rate, r.max_rate)
    }
}

/// Share of the lock and of each jackknife limit the steady turn may use: the rest is the
/// feedback's margin.
pub const MARGIN: f64 = 0.9;

/// The tightest path curvature \[1/m\] on which the last unit can reverse steadily with the
/// towing unit within `MARGIN` of its lock curvature `k_lock` and every hinge within
/// `MARGIN` of its jackknife limit (bisection; the steady turn tightens monotonically).
fn max_curvature(chain: &KinematicChain, k_lock: f64, limits: &[f64; MAX_UNITS]) -> f64 {
    let n = chain.n_units();
    let holds = |k: f64| {
        let mut phi = [0.0; MAX_UNITS];
        chain.steady_for_last(k, &mut phi).is_some_and(|k0| {
            k0.abs() <= MARGIN * k_lock
                && (1..n).all(|j| phi[j - 1].abs() <= MARGIN * limits[j - 1])
        })
    };
    let (mut lo, mut hi) = (0.0, 10.0);
    if holds(hi) {
        return hi;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The LQ gain at path curvature `kappa_p` (module documentation).
fn design(chain: &KinematicChain, kappa_p: f64, r: &Reverser) -> Result<[f64; MAX_STATES], String> {
    let n = chain.n_units();
    let nx = n + 1;
    let mut nominal = [0.0; MAX_UNITS];
    let k0 = chain
        .steady_for_last(-kappa_p, &mut nominal)
        .ok_or_else(|| format!("no steady reversing turn on curvature {kappa_p:.4} 1/m"))?;
    let mut x0 = [0.0; MAX_STATES];
    x0[2..nx].copy_from_slice(&nominal[..n - 1]);
    let h = 1e-6;
    let mut a = DMatrix::<f64>::zeros(nx, nx);
    let mut b = DMatrix::<f64>::zeros(nx, 1);
    let (mut fp, mut fm) = ([0.0; MAX_STATES], [0.0; MAX_STATES]);
    for j in 0..nx {
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        rates_along(chain, &xp, k0, kappa_p, &mut fp);
        rates_along(chain, &xm, k0, kappa_p, &mut fm);
        for i in 0..nx {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    rates_along(chain, &x0, k0 + h, kappa_p, &mut fp);
    rates_along(chain, &x0, k0 - h, kappa_p, &mut fm);
    for i in 0..nx {
        b[(i, 0)] = (fp[i] - fm[i]) / (2.0 * h);
    }
    // Zero-order hold over Δs by the series of exp(A Δs) to the fourth power.
    let ds = DESIGN_STEP;
    let id = DMatrix::<f64>::identity(nx, nx);
    let ad1 = &a * ds;
    let ad2 = &ad1 * &ad1;
    let ad3 = &ad2 * &ad1;
    let ad = &id + &ad1 + &ad2 * 0.5 + &ad3 * (1.0 / 6.0) + &ad3 * &ad1 * (1.0 / 24.0);
    let bd = (&id * ds + &ad1 * (ds / 2.0) + &ad2 * (ds / 6.0) + &ad3 * (ds / 24.0)) * &b;
    let mut q = DMatrix::<f64>::zeros(nx, nx);
    q[(0, 0)] = ds / (r.lateral_scale * r.lateral_scale);
    q[(1, 1)] = ds / (r.heading_scale * r.heading_scale);
    for j in 2..nx {
        q[(j, j)] = ds / (r.articulation_scale * r.articulation_scale);
    }
    let rr = ds / (r.curvature_scale * r.curvature_scale);
    let mut p = q.clone();
    let mut k = DMatrix::<f64>::zeros(1, nx);
    for _ in 0..200_000 {
        let bp = bd.transpose() * &p;
        let s = rr + (&bp * &bd)[(0, 0)];
        k = (&bp * &ad) / s;
        let next = &q + ad.transpose() * &p * (&ad - &bd * &k);
        let change = (&next - &p).abs().max() / next.abs().max().max(1e-300);
        p = next;
        if change < 1e-12 {
            break;
        }
    }
    if k.iter().any(|g| !g.is_finite()) {
        return Err(format!(
            "the reversing gain did not converge at curvature {kappa_p:.4} 1/m"
        ));
    }
    let mut out = [0.0; MAX_STATES];
    for j in 0..nx {
        out[j] = k[(0, j)];
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver::path::Path;
    use crate::vehicle::presets;

    /// The designed loop is stable at every grid curvature: the nonlinear kinematic chain
    /// under the law returns from a 5 cm lateral offset to within 0.1 mm over 400 m.
    #[test]
    fn the_closed_loop_is_stable_on_the_whole_grid() {
        let c = presets::load(presets::DEFAULT).unwrap().unwrap();
        let chain = KinematicChain::new(&c).unwrap();
        let path = Path::builder(0.0, 0.0, std::f64::consts::PI)
            .straight(50.0)
            .build();
        let law = ReverseLaw::new(chain.clone(), &Reverser::new(path)).unwrap();
        let n = chain.n_units();
        for g in 0..GRID {
            let kp = law.max_curvature * (2.0 * g as f64 / (GRID - 1) as f64 - 1.0);
            let gain = law.gains[g];
            // Simulate the linearised closed loop from a unit offset over 400 m.
            let mut nominal = [0.0; MAX_UNITS];
            let k0 = chain.steady_for_last(-kp, &mut nominal).unwrap();
            let mut x = [0.0; MAX_STATES];
            x[2..n + 1].copy_from_slice(&nominal[..n - 1]);
            x[0] = 0.05;
            let mut dx = [0.0; MAX_STATES];
            for _ in 0..40_000 {
                let mut u = k0 - gain[0] * x[0] - gain[1] * x[1];
                for j in 1..n {
                    u -= gain[1 + j] * (x[1 + j] - nominal[j - 1]);
                }
                rates_along(&chain, &x, u, kp, &mut dx);
                for i in 0..n + 1 {
                    x[i] += 0.01 * dx[i];
                }
            }
            assert!(x[0].abs() < 1e-4, "κ_p {kp}: e = {} after 400 m", x[0]);
        }
    }
}
