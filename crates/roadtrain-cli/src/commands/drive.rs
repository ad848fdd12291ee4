//! `roadtrain drive`.
//!
//! Drive one path of a scene (GeoJSON: kerbs, obstacles, overrun areas and paths) with one
//! or more vehicles and check every clearance of their tyre and body envelopes; ranks the
//! vehicles and writes drive.json, conflicts.geojson, envelopes.geojson and the time histories into a
//! directory (docs/scenes.md).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use roadtrain::vehicle::presets;
use roadtrain_cli::text;
use roadtrain_report::output;

use crate::common::*;

// The arguments of `roadtrain drive`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file: GeoJSON (.geojson, .json) or OpenDRIVE (.xodr).
    pub scene: PathBuf,
    /// Id of the GeoJSON scene's path to follow; for an OpenDRIVE scene the route
    /// `X1,Y1:X2,Y2` [m] along the driving lanes from one point to another.
    #[arg(long, allow_hyphen_values = true)]
    pub path: String,
    /// Presets or vehicle TOML files; `all` for every shipped layout [default: the EMS
    /// preset].
    pub vehicles: Vec<String>,
    /// Speed held along the path [km/h]; with --lateral-acceleration the most the driver
    /// goes.
    #[arg(long, allow_negative_numbers = true, default_value_t = 10.0)]
    pub speed: f64,
    /// Slow down for curves: keep the lateral acceleration at most this [m/s²] (a
    /// comfortable driver: 1–2), braking before them at --deceleration and speeding up
    /// after them at 0.5 m/s² [default: --speed all the way].
    #[arg(long, allow_negative_numbers = true)]
    pub lateral_acceleration: Option<f64>,
    /// Deceleration before curves with --lateral-acceleration [m/s²].
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.0)]
    pub deceleration: f64,
    /// The point of the towing unit that follows the path [default: steer-axle].
    #[arg(long, value_enum)]
    pub reference: Option<ReferenceArg>,
    /// Back along the path: it is the last unit's effective axle's, in its
    /// direction of travel, and the reversing driver follows it (docs/driver.md); the
    /// vehicle starts facing against the path's first direction.
    #[arg(long)]
    pub reverse: bool,
    /// Also write each vehicle's time history (`<vehicle>.csv`, every column; about 6 MB
    /// per minute of driving).
    #[arg(long)]
    pub histories: bool,
    /// Output directory.
    #[arg(long, default_value = "drive")]
    pub out: PathBuf,
    /// Exit with status 4 when a vehicle does not fit (a conflict, or off the drawn path), for pipelines that gate on verdicts
    /// (without it a FAIL is a result, and the exit status is 0).
    #[arg(long)]
    pub strict: bool,
}

/// Runs `roadtrain drive`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        scene,
        path,
        vehicles,
        speed,
        lateral_acceleration,
        deceleration,
        reference,
        reverse,
        histories,
        out,
        strict,
    } = a;
    if reverse && (lateral_acceleration.is_some() || reference.is_some()) {
        bail!("--reverse follows the path with the last unit's axle at --speed: --lateral-acceleration and --reference do not apply");
    }
    let comfort = match lateral_acceleration {
        None => None,
        Some(a) => Some(roadtrain::scene::drive::Comfort {
            lateral: within("--lateral-acceleration", a, (0.1, 8.0), "m/s²")?,
            deceleration: within("--deceleration", deceleration, (0.1, 8.0), "m/s²")?,
        }),
    };
    drive_command(
        &scene, path, &vehicles, speed, comfort, reference, reverse, histories, &out, strict,
    )
}

/// An OpenDRIVE route's `--path`: `X1,Y1:X2,Y2` \[m\], from and to.
fn route_ends(spec: &str) -> Result<((f64, f64), (f64, f64))> {
    roadtrain::scene::opendrive::route_ends(spec).ok_or_else(|| {
        anyhow::anyhow!(
            "--path `{spec}`: an OpenDRIVE scene's path is a route `X1,Y1:X2,Y2` [m] from one \
             point to another"
        )
    })
}

/// `roadtrain drive`: every vehicle through one path of a scene, ranked by clearance.
#[allow(clippy::too_many_arguments)]
fn drive_command(
    scene_file: &Path,
    path: String,
    vehicles: &[String],
    speed_kmh: f64,
    comfort: Option<roadtrain::scene::drive::Comfort>,
    reference: Option<ReferenceArg>,
    reverse: bool,
    histories: bool,
    out: &Path,
    strict: bool,
) -> Result<ExitCode> {
    let name = scene_file.to_string_lossy().to_string();
    let text = text::read(scene_file).with_context(|| format!("cannot read scene `{name}`"))?;
    let is_xodr = scene_file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xodr"));
    let scene = if is_xodr {
        let (from, to) = route_ends(&path)?;
        roadtrain::scene::opendrive::read(&text, &name, &path, from, to)?
    } else {
        roadtrain::scene::geojson::read(&text, &name)?
    };
    let speed = within("--speed", speed_kmh, (0.5, 60.0), "km/h")? / 3.6;
    let every = vehicles.len() == 1 && vehicles[0] == "all";
    let names: Vec<String> = match vehicles {
        [] => vec![presets::DEFAULT.to_string()],
        _ if every => all_presets(),
        v => v.to_vec(),
    };
    let loaded = names
        .iter()
        .map(|n| Ok((n.clone(), load_vehicle(Some(n))?)))
        .collect::<Result<Vec<_>>>()?;
    let spec = roadtrain::scene::drive::DriveSpec {
        path,
        speed,
        reference: reference_point(reference),
        comfort,
        reverse,
    };
    // The path is checked once, so a wrong id or a broken path is an error, not a row of the
    // table; what depends on the vehicle (its length, its axles) is checked per vehicle.
    roadtrain::scene::drive::driver_path(scene.require_path(&spec.path)?)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let start = std::time::Instant::now();
    // Progress on a terminal, once the drives have taken more than two seconds.
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let progress = |done: usize, of: usize| {
        let t = start.elapsed().as_secs_f64();
        if terminal && t > 2.0 {
            eprint!("\r{done} of {of} vehicle(s) driven ({t:.1} s)");
            if done == of {
                eprintln!();
            }
        }
    };
    let entries = roadtrain_report::drive::run_with_progress(&loaded, &scene, &spec, &progress);
    if !every {
        if let Some(e) = entries.iter().find(|e| e.drive.is_err()) {
            bail!("{}: {}", e.label, e.drive.as_ref().err().unwrap());
        }
    }
    let dir = output::OutDir::create(out)?;
    roadtrain_report::drive::write(
        &output::Dir(dir.path()),
        &name,
        &scene,
        &spec,
        &entries,
        histories,
    )?;
    dir.commit()?;
    say(&roadtrain_report::drive::table(&entries))?;
    eprintln!(
        "{} vehicle(s) driven along `{}` in {:.1} s; drive.json, conflicts.geojson, envelopes.geojson and drive.html in {}",
        entries.len(),
        spec.path,
        start.elapsed().as_secs_f64(),
        out.display()
    );
    let incomplete = entries
        .iter()
        .any(|e| e.drive.as_ref().is_ok_and(|d| !d.completed()));
    if incomplete {
        eprintln!("error: some runs did not complete: they have no verdict");
        return Ok(ExitCode::from(INCOMPLETE));
    }
    let failing: Vec<&str> = entries
        .iter()
        .filter(|e| e.drive.as_ref().is_ok_and(|d| d.fits() == Some(false)))
        .map(|e| e.label.as_str())
        .collect();
    Ok(verdict_status(strict, &failing))
}
