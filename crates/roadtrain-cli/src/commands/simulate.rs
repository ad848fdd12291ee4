//! `roadtrain simulate`.
//!
//! Drive a vehicle through a standard manoeuvre (--manoeuvre) or an open-loop steer input,
//! and write the time histories as CSV (and its events beside it).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use roadtrain::driver::{PathFollower, SpeedControl};
use roadtrain::manoeuvre;
use roadtrain::number::short;
use roadtrain::sim::{output_columns, simulate_streaming, Inputs, Method, Settings};
use roadtrain::trajectory::StopReason;
use roadtrain::vehicle::Combination;
use roadtrain_cli::spec;
use roadtrain_report::output;

use crate::common::*;

#[derive(clap::Args)]
pub struct Args {
    /// Preset name or path to a vehicle TOML file [default: the EMS preset].
    pub vehicle: Option<String>,
    /// A manoeuvre of the catalogue (see `roadtrain manoeuvres`); replaces --steer, --speed
    /// and --duration.
    #[arg(long)]
    pub manoeuvre: Option<String>,
    /// Hold an input channel of the stepping simulator from t = 0, NAME=VALUE in SI units
    /// (repeatable; docs/cosimulation.md): e.g. wheel_truck_a1_l_mu_scale=0.2 for ice under
    /// one wheel, wheel_semitrailer_a1_r_brake_torque_n_m=5000, speed_controller_on=0.
    #[arg(long = "input", value_name = "NAME=VALUE")]
    pub input: Vec<String>,
    /// Set a manoeuvre parameter, KEY=VALUE (repeatable), e.g. --set speed_kmh=80.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Driver road-wheel angle: const:2deg | step:amp=2deg,start=1s |
    /// ramp:amp=5deg,rate=1deg/s,start=1s | sine:amp=2deg,freq=0.4Hz[,start=0s] |
    /// single-sine:amp=1.5deg,freq=0.4Hz,start=1s | file:steer.csv (columns t_s and steer_rad or steer_deg).
    /// [default: const:0deg]
    #[arg(long)]
    pub steer: Option<String>,
    /// Speed [km/h]: initial speed, and the target the speed controller holds.
    #[arg(long, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// The --steer angles are steering-wheel angles: divide them by this ratio [-] (e.g. 20).
    #[arg(long, allow_negative_numbers = true)]
    pub steering_ratio: Option<f64>,
    /// Follow a path instead of --steer: a CSV of waypoints (columns x_m, y_m) in the frame
    /// where the reference point starts at (0, 0) heading along +x.
    #[arg(long)]
    pub path: Option<PathBuf>,
    /// The point that follows --path [default: steer-axle].
    #[arg(long, value_enum)]
    pub reference: Option<ReferenceArg>,
    /// Roll freely from --speed instead of holding it (no drive force).
    #[arg(long)]
    pub free_rolling: bool,
    /// Simulated time [s] [default with a manoeuvre: the manoeuvre's].
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Output sample interval [s].
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.01)]
    pub dt: f64,
    /// Only the columns whose names match one of these globs (`*`, `?`, `[…]`), comma
    /// separated, e.g. `phi*,unit2_*`; `t_s` is always written first [default: every column].
    #[arg(long)]
    pub columns: Option<String>,
    /// Time stepper [default: the manoeuvre's — ros34pw2 at rtol 1e-5 with steps up to 0.2 s
    /// for the two walking-speed turns (pbs-low-speed-turn, eu-turning-circle), where it is
    /// measured faster, dp5 otherwise].
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// RK4 step [s] (1e-5 … 0.05) [default: 0.001].
    #[arg(long, allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Relative tolerance of the adaptive methods (1e-12 … 0.1) [default: the manoeuvre's
    /// when its own method runs, else 1e-6].
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive methods (1e-14 … 1) [default: the manoeuvre's when
    /// its own method runs, else 1e-8].
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Articulation angle that ends the run as a jackknife [deg].
    #[arg(long, allow_negative_numbers = true, default_value_t = 90.0)]
    pub jackknife_deg: f64,
    /// The road's peak friction [-] (0.8: the dry sealed road; 0.35: snow). Every tyre
    /// realises its friction_coefficient × μ / 0.8 at its static load (the presets' tyres: μ)
    /// [default: a manoeuvre's `mu`, else 0.8].
    #[arg(long, allow_negative_numbers = true)]
    pub mu: Option<f64>,
    /// Brake application TARGET:LEVEL@START[/RAMP], repeatable: TARGET = all | towing |
    /// trailer | UNIT[.aK] with an optional -left / -right; LEVEL = 0.4g | 3m/s2 | 8000Nm (per
    /// hub) | lock. The driver leaves the throttle from the first brake start.
    /// Examples: all:0.4g@2s, trailer-left:0.2g@1s/0.5s, truck.a2:lock@3s.
    #[arg(long)]
    pub brake: Vec<String>,
    /// Road grade, rising positive: a percentage (`6`, `-4%`) or a CSV profile against
    /// station (columns `station_m`, `slope_pct`; along --path, or the world x-axis)
    /// [default: the manoeuvre's `grade_pct`, else level].
    #[arg(long, allow_hyphen_values = true)]
    pub grade: Option<String>,
    /// Road cross-slope, falling to the right positive: a percentage or a CSV profile as for
    /// --grade [default: the manoeuvre's `cross_slope_pct`, else level].
    #[arg(long, allow_hyphen_values = true)]
    pub cross_slope: Option<String>,
    /// A rough road: a CSV of the two wheel tracks' elevations (columns `station_m`, `left_m`,
    /// `right_m` [m], a `# track_spacing_m = B` line for the tracks' distance, else 1.8 m),
    /// stations as for --grade; it replaces a manoeuvre's own (TASP's shipped ISO 8608 class
    /// C profile). `roadtrain road-profile` writes one; a measured profile loads the same way.
    #[arg(long, value_name = "CSV")]
    pub road_profile: Option<PathBuf>,
    /// Drive through the vehicle file's powertrain (engine torque curve, clutch, gears,
    /// shifts) instead of putting the speed controller's force on the driven hubs directly.
    #[arg(long)]
    pub powertrain: bool,
    /// Anti-lock braking on the axles fitted with it (the vehicle file's `abs`, default every
    /// braked axle) [default: the manoeuvre's `abs`, else off: braked wheels may lock].
    #[arg(long)]
    pub abs: bool,
    /// Roll model: `quasi-static` (the steady roll balance) or `dynamic` (roll degrees of
    /// freedom of every body and axle; a rollover ends the run) [default: the vehicle file's
    /// `roll`, else quasi-static].
    #[arg(long, value_parser = ["quasi-static", "dynamic"])]
    pub roll: Option<String>,
    /// Wheel model: `dynamic` (every hub spins against its tyres) or `quasi-static` (no spin:
    /// each hub's slip solved from its torque balance, the spin inertia rolling with the
    /// contacts; faster, for screening; refused where a run needs spin) [default: the vehicle
    /// file's `wheels`, else dynamic].
    #[arg(long, value_parser = ["dynamic", "quasi-static"])]
    pub wheels: Option<String>,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the run as an animated plan (SVG, plays in a browser or as an image): the
    /// bodies moving over the path of the driver's reference point.
    #[arg(long)]
    pub animation: Option<PathBuf>,
}

/// Runs `roadtrain simulate`: the run's inputs and settings from the flags, every refusal
/// before the first file is written, the run streamed to the CSV, then its events, the
/// animation and a reversing run's measures.
pub fn run(a: Args) -> Result<ExitCode> {
    let combination = load_vehicle(a.vehicle.as_deref())?;
    let (mut inputs, mut settings) = prepared(&a, &combination)?;
    limits(&a, &mut settings)?;
    settings.method = method(&a, settings.method)?;
    fidelity(&a, &combination, &mut settings)?;
    road_and_brakes(&a, &combination, &mut inputs)?;
    if let Some(why) = roadtrain::wheel_slip::refusal(&combination, &inputs, &settings) {
        bail!("{why}");
    }
    let channels = channels(&a, &combination, &inputs, &settings)?;
    // The result's files (the CSV, its events, the animation) are replaced together, once
    // every one is written.
    let mut result = output::Staged::new();
    let (trajectory, events) = streamed(
        &a,
        &combination,
        (&inputs, &settings),
        &channels,
        &mut result,
    )?;
    result.write(&events, |file| output::events_csv(file, &trajectory))?;
    // The streamed run kept no samples: for the animation and a reversing run's measures,
    // the same run again in memory (bit-identical).
    let tasp = a.manoeuvre.as_deref() == Some("tasp");
    let measured = (inputs.reverse.is_some() || tasp) && channels.is_empty();
    let kept = (a.animation.is_some() || measured)
        .then(|| roadtrain::sim::simulate(&combination, &inputs, &settings));
    if let (Some(path), Some(t)) = (&a.animation, &kept) {
        let title = format!(
            "{}, {} ({:.1} s)",
            combination.name,
            a.manoeuvre.as_deref().unwrap_or("simulate"),
            t.stop_time
        );
        let svg = roadtrain_report::animation::animated_plan(&combination, t, &title, 720.0);
        result.write(path, |file| {
            Ok(std::io::Write::write_all(file, svg.as_bytes())?)
        })?;
    }
    result.commit()?;
    if let (Some(law), Some(t)) = (&inputs.reverse, &kept) {
        reversing_measures(&combination, law, t);
    }
    if let (true, Some(t)) = (tasp, &kept) {
        tasp_measure(&a, &combination, &inputs, t)?;
    }
    eprintln!(
        "{}: {} samples to {} ({}; t = {:.3} s, {} right-hand-side evaluations)",
        combination.name,
        trajectory.samples,
        a.out.display(),
        trajectory.stop,
        trajectory.stop_time,
        trajectory.n_rhs
    );
    for e in &trajectory.events {
        eprintln!("  t = {:.3} s: {}", e.time, e.what);
    }
    Ok(match trajectory.stop {
        StopReason::Diverged { .. } | StopReason::Budget { .. } => ExitCode::from(INCOMPLETE),
        _ => ExitCode::SUCCESS,
    })
}

/// The inputs and settings of the manoeuvre `--manoeuvre` names with its `--set` values, or of
/// the open-loop run the other flags give.
fn prepared(a: &Args, combination: &Combination) -> Result<(Inputs, Settings)> {
    Ok(match &a.manoeuvre {
        Some(name) => {
            let m = manoeuvre::find(name).with_context(|| {
                let names: Vec<&str> = manoeuvre::CATALOGUE.iter().map(|m| m.name).collect();
                format!(
                    "no manoeuvre `{name}`; the catalogue has {}",
                    names.join(", ")
                )
            })?;
            if a.speed.is_some() || a.steer.is_some() || a.free_rolling {
                bail!("--manoeuvre sets steer and speed itself: use --set speed_kmh=… instead of --speed, --steer or --free-rolling");
            }
            for (flag, given) in [
                ("--path", a.path.is_some()),
                ("--reference", a.reference.is_some()),
                ("--steering-ratio", a.steering_ratio.is_some()),
            ] {
                if given {
                    bail!("{flag} has no effect with --manoeuvre, which drives the vehicle itself");
                }
            }
            let run = m.prepare(combination, &m.values(&sets(a)?)?)?;
            (run.inputs, run.settings)
        }
        None => {
            if !a.set.is_empty() {
                bail!("--set applies to a --manoeuvre");
            }
            open_loop_run(a, combination)?
        }
    })
}

/// The run's end time, sample interval, jackknife limit and road friction from the flags,
/// within their bounds (at most [`MAX_SAMPLES`] samples).
fn limits(a: &Args, settings: &mut Settings) -> Result<()> {
    if let Some(d) = a.duration {
        settings.duration = within("--duration", d, MAX_DURATION, "s")?;
    }
    settings.output_interval = within("--dt", a.dt, (1e-4, 10.0), "s")?;
    if settings.duration / settings.output_interval > MAX_SAMPLES {
        bail!(
            "--duration {} s at --dt {} s would write {} samples; at most {} (raise --dt)",
            short(settings.duration),
            short(settings.output_interval),
            short((settings.duration / settings.output_interval).ceil()),
            short(MAX_SAMPLES)
        );
    }
    settings.jackknife_limit =
        within("--jackknife-deg", a.jackknife_deg, (1.0, 180.0), "°")?.to_radians();
    if let Some(mu) = a.mu {
        settings.road_friction = within("--mu", mu, roadtrain::ROAD_FRICTION_RANGE, "")?;
    }
    Ok(())
}

/// The time stepper `--method` asks for (the run's own by default), with its tolerances or
/// fixed step.
fn method(a: &Args, own_method: Method) -> Result<Method> {
    let own = match own_method {
        Method::Auto { .. } => MethodArg::Auto,
        Method::Rosenbrock { .. } => MethodArg::Ros34pw2,
        Method::Rk4 { .. } => MethodArg::Rk4,
        Method::DormandPrince { .. } => MethodArg::Dp5,
    };
    let method = a.method.unwrap_or(own);
    // The run's own error control (a manoeuvre's, or the defaults) unless another method is
    // asked for: then that method at the default tolerances and step limit.
    let (own_rtol, own_atol, h_max) = match own_method {
        Method::DormandPrince { rtol, atol, h_max }
        | Method::Auto { rtol, atol, h_max }
        | Method::Rosenbrock { rtol, atol, h_max }
            if method == own =>
        {
            (rtol, atol, h_max)
        }
        _ => (1e-6, 1e-8, 0.05),
    };
    Ok(match method {
        MethodArg::Rk4 => {
            if a.rtol.is_some() || a.atol.is_some() {
                bail!("--rtol and --atol set the error control of the adaptive methods (dp5, ros34pw2, auto); RK4 takes a fixed --step");
            }
            // Tyre relaxation and the load lag have time constants down to ≈ 10–20 ms.
            Method::Rk4 {
                h: within("--step", a.step.unwrap_or(0.001), (1e-5, 0.05), "s")?,
            }
        }
        MethodArg::Dp5 | MethodArg::Ros34pw2 | MethodArg::Auto => {
            if a.step.is_some() {
                bail!("--step is the fixed step of --method rk4; the adaptive methods choose their own (set --rtol, --atol)");
            }
            let rtol = within("--rtol", a.rtol.unwrap_or(own_rtol), (1e-12, 0.1), "")?;
            let atol = within("--atol", a.atol.unwrap_or(own_atol), (1e-14, 1.0), "")?;
            match method {
                MethodArg::Dp5 => Method::DormandPrince { rtol, atol, h_max },
                MethodArg::Auto => Method::Auto { rtol, atol, h_max },
                _ => Method::Rosenbrock { rtol, atol, h_max },
            }
        }
    })
}

/// `--powertrain` and `--abs`, refused for a vehicle without them.
fn fidelity(a: &Args, combination: &Combination, settings: &mut Settings) -> Result<()> {
    if a.powertrain {
        if combination.powertrain.is_none() {
            bail!(
                "--powertrain: `{}` has no `powertrain` table in its vehicle file",
                combination.name
            );
        }
        settings.powertrain = true;
    }
    if a.abs {
        if !combination.has_abs() {
            bail!(
                "--abs: `{}` has no axle with anti-lock braking (every axle has `abs = false` or `braked = false`)",
                combination.name
            );
        }
        settings.abs = true;
    }
    // The flag overrides; without it the manoeuvre's choice (TASP: dynamic) or the file's.
    if let Some(r) = a.roll.as_deref() {
        settings.roll = Some(
            roadtrain::roll::roll_model(r, combination)
                .map_err(|e| anyhow::anyhow!("--roll {e}"))?,
        );
    } else if settings.roll == Some(roadtrain::vehicle::spec::RollModel::Dynamic) {
        roadtrain::roll::roll_model("dynamic", combination)
            .map_err(|e| anyhow::anyhow!("--manoeuvre's roll model, {e}"))?;
    }
    if let Some(w) = a.wheels.as_deref() {
        settings.wheels = Some(
            roadtrain::vehicle::spec::WheelModel::parse(w)
                .map_err(|e| anyhow::anyhow!("--wheels {e}"))?,
        );
    }
    Ok(())
}

/// The road's grade and cross-slope and the brake applications from the flags.
fn road_and_brakes(a: &Args, combination: &Combination, inputs: &mut Inputs) -> Result<()> {
    if let Some(g) = &a.grade {
        inputs.road.grade = spec::slope(g, "--grade")?;
    }
    if let Some(q) = &a.cross_slope {
        inputs.road.cross_slope = spec::slope(q, "--cross-slope")?;
    }
    for b in &a.brake {
        inputs.brakes.push(spec::brake(b, combination, "--brake")?);
    }
    if let Some(file) = &a.road_profile {
        let text = roadtrain_report::text::read(file)?;
        let profile = roadtrain::roughness::TwoTrack::from_csv(&text, &file.display().to_string())
            .map_err(anyhow::Error::msg)?;
        inputs.road.roughness = Some(std::sync::Arc::new(profile));
    }
    Ok(())
}

/// The `--input` channels, each checked against a stepping simulator of the run before
/// anything is written: a bad channel leaves no file.
fn channels(
    a: &Args,
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
) -> Result<Vec<(String, f64)>> {
    let channels = a
        .input
        .iter()
        .map(|kv| spec::input_value(kv))
        .collect::<Result<Vec<_>>>()?;
    // Checked before anything is written: a bad channel leaves no file.
    if !channels.is_empty() {
        let mut probe = roadtrain::simulator::Simulator::with_inputs(combination, inputs, settings)
            .map_err(|e| anyhow::anyhow!("--input: {e}"))?;
        for (name, value) in &channels {
            probe
                .set_input(name, *value)
                .map_err(|e| anyhow::anyhow!("--input: {e}"))?;
        }
    }
    Ok(channels)
}

/// The run, its samples streamed into `result`'s file for `--out` as it goes (memory does not
/// grow with the duration), with a braking run's stopping distance among its events; and
/// where its events go. Every refusal comes before the first file is written.
fn streamed(
    a: &Args,
    combination: &Combination,
    (inputs, settings): (&Inputs, &Settings),
    channels: &[(String, f64)],
    result: &mut output::Staged,
) -> Result<(roadtrain::trajectory::Trajectory, PathBuf)> {
    // The samples go to the file as the run goes: memory does not grow with the duration.
    let columns = output_columns(combination, inputs, settings);
    let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
    let selected = match &a.columns {
        Some(spec) => select_columns(spec, &names)?,
        None => (0..names.len()).collect(),
    };
    let mut done = None;
    // A braking run's stopping distance, from the first brake application (streamed).
    let brake_start = inputs
        .brakes
        .iter()
        .map(|b| b.start)
        .fold(f64::INFINITY, f64::min);
    let position = ["t_s", "unit0_x_m", "unit0_y_m"].map(|c| names.iter().position(|n| *n == c));
    let mut stopping = roadtrain::measure::braking::StoppingDistance::from(brake_start);
    // Every refusal before the first file is written: the flags, and the files the run
    // writes as one result (run.csv, its events, the animation).
    if a.animation.is_some() && !channels.is_empty() {
        bail!("--animation takes no --input channels");
    }
    let events = output::events_path(&a.out);
    let mut outputs = vec![a.out.as_path(), events.as_path()];
    outputs.extend(a.animation.as_deref());
    output::check_outputs(&outputs)?;
    result.write(&a.out, |file| {
        let mut w = output::NumberCsv::new(
            std::io::BufWriter::new(file),
            selected.iter().map(|&k| names[k]),
        )?;
        let mut sink = |row: &[f64]| {
            if let [Some(t), Some(x), Some(y)] = position {
                stopping.add(row[t], row[x], row[y]);
            }
            w.row(selected.iter().map(|&k| row[k]))
                .map_err(|e| e.to_string())
        };
        let t = if channels.is_empty() {
            simulate_streaming(combination, inputs, settings, &mut sink)
        } else {
            roadtrain::simulator::simulate_with_channels(
                combination,
                inputs,
                settings,
                channels,
                &mut sink,
            )
            .map_err(|e| anyhow::anyhow!("--input: {e}"))?
        };
        w.flush()?;
        if let StopReason::Interrupted { reason } = &t.stop {
            bail!("{reason}");
        }
        done = Some(t);
        Ok(())
    })?;
    let mut trajectory = done.expect("the run finished");
    if brake_start.is_finite() && matches!(trajectory.stop, StopReason::Stopped { .. }) {
        trajectory.events.push(roadtrain::trajectory::Event {
            time: trajectory.stop_time,
            what: format!(
                "stopping distance: {:.2} m from the brake application at t = {:.3} s (the towing unit's path)",
                stopping.distance, brake_start
            ),
        });
    }
    Ok((trajectory, events))
}

/// The `--set` parameters of the manoeuvre, as (key, value).
fn sets(a: &Args) -> Result<Vec<(String, f64)>> {
    a.set.iter().map(|kv| spec::key_value(kv)).collect()
}

/// A TASP run's swept width on the terminal, judged by the PBS levels (`docs/measures.md`):
/// the way to measure TASP on a road profile of one's own (`--road-profile`).
fn tasp_measure(
    a: &Args,
    combination: &Combination,
    inputs: &Inputs,
    t: &roadtrain::trajectory::Trajectory,
) -> Result<()> {
    let m = manoeuvre::find("tasp").expect("catalogue manoeuvre");
    let (from, to) = manoeuvre::tasp::tasp_window(&m.values(&sets(a)?)?);
    match roadtrain::measure::tasp(combination, inputs, t, (from, to)) {
        Ok(w) => {
            let v = roadtrain::measure::levels::TASP.judge(w.width);
            let level = v.level.map_or("none".into(), |l| format!("level {l}"));
            eprintln!(
                "TASP {:.3} m (PBS {level}): leftmost {:+.3} m, rightmost {:+.3} m from the line over {from:.0} … {to:.0} m, the steer axle within {:.0} mm of it",
                w.width,
                w.left,
                w.right,
                w.steer_axle_error * 1000.0
            );
        }
        Err(e) => eprintln!("TASP: not measured: {e}"),
    }
    Ok(())
}

/// A completed reversing run's measures on the terminal: tracking, the hinges against their
/// limits, the steering, and for a run that turns round the road it needs.
fn reversing_measures(
    combination: &Combination,
    law: &roadtrain::driver::ReverseLaw,
    t: &roadtrain::trajectory::Trajectory,
) {
    if t.stop != StopReason::EndTime {
        eprintln!(
            "reversing: no measures, the run did not complete ({} at t = {:.2} s)",
            t.stop, t.stop_time
        );
        return;
    }
    let n = combination.n_units();
    if let Some(r) = roadtrain::measure::reversing::reversing(t, &law.limits[..n - 1]) {
        let hinges: Vec<String> = r
            .articulation
            .iter()
            .enumerate()
            .map(|(j, (peak, limit))| {
                format!(
                    "hinge {} {:.1}° of {:.1}°",
                    j + 1,
                    peak.to_degrees(),
                    limit.to_degrees()
                )
            })
            .collect();
        eprintln!(
            "reversing: the last axle within {:.3} m of its path ({:.3} m at the end); {}; steer at most {:.1}°, {:.2} rad of travel",
            r.tracking_error,
            // A miss that rounds to zero prints 0.000, not −0.000.
            if r.final_error.abs() < 5e-4 { 0.0 } else { r.final_error },
            hinges.join(", "),
            r.peak_steer.to_degrees(),
            r.steer_travel
        );
    }
    // A run that turns round: the straight road it needs, and how far it turned.
    if t.events
        .iter()
        .any(|e| e.what.starts_with("direction of travel changed"))
    {
        let g = roadtrain::measure::Geometry::new(combination, t);
        let (width, _) = roadtrain::measure::reversing::road_width(&g);
        let heading = t.get("unit0_heading_rad");
        eprintln!(
            "turning round: the bodies sweep a straight road {width:.2} m wide; the towing unit turned {:.1}°",
            (heading[heading.len() - 1] - heading[0]).to_degrees()
        );
    }
}

/// Inputs and settings of an open-loop run from --steer, --speed, --duration.
fn open_loop_run(a: &Args, combination: &Combination) -> Result<(Inputs, Settings)> {
    let mut steer = spec::steer(a.steer.as_deref().unwrap_or("const:0deg"))?;
    if let Some(r) = a.steering_ratio {
        if a.path.is_some() {
            bail!("--steering-ratio scales --steer and has no effect with --path");
        }
        steer = steer.scaled(1.0 / within("--steering-ratio", r, (1.0, 100.0), "")?);
    }
    if a.reference.is_some() && a.path.is_none() {
        bail!("--reference chooses the point that follows --path: it needs --path");
    }
    let driver = match &a.path {
        None => None,
        Some(p) => {
            if a.steer.is_some() {
                bail!("--path and --steer exclude each other");
            }
            if combination.driver_axle().is_none() {
                bail!(
                    "`{}` has no driver-steered axle to follow --path with",
                    combination.name
                );
            }
            let reference = reference_point(a.reference);
            Some(PathFollower::new(
                spec::waypoints(&p.to_string_lossy())?,
                reference,
            ))
        }
    };
    let speed = within(
        "--speed",
        a.speed.context("--speed is needed without a --manoeuvre")?,
        (0.1, 250.0),
        "km/h",
    )? / 3.6;
    let duration = a
        .duration
        .context("--duration is needed without a --manoeuvre")?;
    let control = if a.free_rolling {
        SpeedControl::FreeRolling
    } else {
        if !combination
            .units
            .iter()
            .any(|u| u.axles.iter().any(|x| x.driven))
        {
            bail!(
                "`{}` has no driven axle, so it cannot hold --speed; add --free-rolling",
                combination.name
            );
        }
        SpeedControl::Hold { target: speed }
    };
    Ok((
        Inputs {
            driver,
            ..Inputs::new(steer, control, speed)
        },
        Settings::new(within("--duration", duration, MAX_DURATION, "s")?),
    ))
}

/// The indices of the columns `spec` (comma-separated globs) selects, in the run's column
/// order, `t_s` first; a glob that matches nothing is an error naming the nearest columns.
fn select_columns(spec: &str, names: &[&str]) -> Result<Vec<usize>> {
    let mut keep = vec![false; names.len()];
    keep[0] = true;
    for glob in spec.split(',').map(str::trim).filter(|g| !g.is_empty()) {
        let p = glob::Pattern::new(glob)
            .with_context(|| format!("--columns `{glob}`: not a glob pattern"))?;
        let mut any = false;
        for (k, n) in names.iter().enumerate() {
            if p.matches(n) {
                keep[k] = true;
                any = true;
            }
        }
        if !any {
            let mut near: Vec<(f64, &str)> = names
                .iter()
                .map(|n| (strsim::jaro_winkler(glob, n), *n))
                .collect();
            near.sort_by(|a, b| b.0.total_cmp(&a.0));
            let near: Vec<&str> = near.iter().take(4).map(|x| x.1).collect();
            bail!(
                "--columns `{glob}` matches no column; nearest: {} (docs/output-columns.md lists them)",
                near.join(", ")
            );
        }
    }
    Ok((0..names.len()).filter(|&k| keep[k]).collect())
}

/// Simulated time a run may ask for \[s\].
const MAX_DURATION: (f64, f64) = (1e-3, 1e4);
/// Samples a run may write.
const MAX_SAMPLES: f64 = 1e6;
