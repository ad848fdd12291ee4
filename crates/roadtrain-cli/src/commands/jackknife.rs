//! `roadtrain jackknife`.
//!
//! Reversing limits of a vehicle: each hinge's jackknife (critical) angle at a steering
//! lock and the tightest path radius its last axle can back along steadily
//! (docs/driver.md, Jackknife limits).

use std::process::ExitCode;

use anyhow::Result;

use crate::common::*;

// The arguments of `roadtrain jackknife`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file or preset name [default: the EMS preset].
    pub vehicle: Option<String>,
    /// Steering lock, road-wheel angle of the kinematic bicycle [°].
    #[arg(long, default_value_t = 45.0)]
    pub lock_deg: f64,
}

/// Runs `roadtrain jackknife`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args { vehicle, lock_deg } = a;
    jackknife_command(vehicle.as_deref(), lock_deg)
}

/// `roadtrain jackknife`: the kinematic chain's reversing limits.
fn jackknife_command(vehicle: Option<&str>, lock_deg: f64) -> Result<ExitCode> {
    use roadtrain::driver::{Path, ReverseLaw, Reverser};
    use roadtrain::kinematics::KinematicChain;
    // A real steering lock: from 1° (below, the tightest radius is kilometres and the limits
    // mean nothing) to 80°.
    within("--lock-deg", lock_deg, (1.0, 80.0), "°")?;
    let c = load_vehicle(vehicle)?;
    let chain = KinematicChain::new(&c).map_err(anyhow::Error::msg)?;
    let mut reverser = Reverser::new(
        Path::builder(0.0, 0.0, std::f64::consts::PI)
            .straight(1.0)
            .build(),
    );
    reverser.max_angle = lock_deg.to_radians();
    let law = ReverseLaw::new(chain.clone(), &reverser).map_err(anyhow::Error::msg)?;
    say(&format!(
        "{}: steering wheelbase {:.3} m, lock {lock_deg:.1}°\n",
        c.name, chain.wheelbase
    ))?;
    say("hinge  units                              L_j [m]  M_j-1 [m]  jackknife limit [°]\n")?;
    for j in 1..c.n_units() {
        say(&format!(
            "{j:>5}  {:<34} {:>7.3}  {:>9.3}  {:>19.1}\n",
            format!("{} – {}", c.units[j - 1].name, c.units[j].name),
            chain.front[j],
            chain.rear[j - 1],
            law.limits[j - 1].to_degrees()
        ))?;
    }
    say(&format!(
        "tightest steady reversing radius of the last axle, within 90 % of the lock and of the limits: {:.2} m\n",
        1.0 / law.max_curvature
    ))?;
    Ok(ExitCode::SUCCESS)
}
