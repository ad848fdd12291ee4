//! `roadtrain rollover`.
//!
//! The static rollover threshold of a vehicle by every method roadtrain has, side by side
//! (docs/measures.md, `srt`): the simulated tilt table and the slowly increasing steady turn
//! on the dynamic roll model, Winkler's compliant-vehicle formula, the quasi-static estimate
//! and the rigid bound T/(2h).

use std::process::ExitCode;

use anyhow::Result;

use crate::common::*;

// The arguments of `roadtrain rollover`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file or preset name [default: the EMS preset].
    pub vehicle: Option<String>,
    /// Rate of the ramp-steer test's speed ramp on the 100 m circle [m/s²].
    #[arg(long, default_value_t = roadtrain::measure::RAMP_STEER_RATE)]
    pub rate: f64,
    /// Run the ramp-steer test on the vehicle's own differentials (by default every driven
    /// axle's is locked for the test).
    #[arg(long)]
    pub open_differentials: bool,
}

/// Runs `roadtrain rollover`.
pub fn run(a: Args) -> Result<ExitCode> {
    use roadtrain::loads::GRAVITY;
    within("--rate", a.rate, (0.005, 1.0), "m/s²")?;
    let c = load_vehicle(a.vehicle.as_deref())?;
    say(&format!("{}: static rollover threshold [g]\n", c.name))?;
    match roadtrain::tilt::tilt_table(&c) {
        Ok(t) => say(&format!(
            "  {:<36}{:.3}  at {:.2}°: {}\n",
            "tilt table (dynamic roll model)",
            t.srt_g,
            t.angle.to_degrees(),
            t.criterion
        ))?,
        Err(e) => say(&format!("  {:<36}not measured: {e}\n", "tilt table"))?,
    }
    let r = roadtrain::measure::ramp_steer_srt(&c, a.rate, !a.open_differentials)
        .map_err(anyhow::Error::msg)?;
    let diffs = if a.open_differentials {
        "open"
    } else {
        "locked"
    };
    match r.srt_g {
        Some(s) => say(&format!(
            "  {:<36}{s:.3}  rollover at {:.1} s ({:.3} m/s² ramp, differentials {diffs})\n",
            "ramp steer on R = 100 m", r.time, a.rate
        ))?,
        None => say(&format!(
            "  {:<36}not measured: the run ended without the rearmost group's rollover ({} at {:.1} s), {:.3} g reached while the speed rose (differentials {diffs})\n",
            "ramp steer on R = 100 m", r.outcome, r.time, r.reached_g
        ))?,
    }
    say(&format!(
        "  {:<36}{:.3}\n",
        "Winkler's compliant-vehicle formula",
        roadtrain::tilt::compliant_srt(&c)
    ))?;
    if let Some((s, first)) = roadtrain::measure::static_rollover_threshold(&c) {
        say(&format!(
            "  {:<36}{:.3}  (rearmost roll-coupled unit from `{}`)\n",
            "quasi-static estimate",
            s / GRAVITY,
            c.units[first].name
        ))?;
        if let Some(bound) = roadtrain::measure::rigid_srt_bound(&c, first) {
            say(&format!(
                "  {:<36}{bound:.3}  (h = {:.3} m)\n",
                "rigid bound T/(2h)",
                roadtrain::measure::group_cog_height(&c, first)
            ))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
