//! `roadtrain`: the command-line test bench.

use roadtrain_cli::{spec, text};
use roadtrain_report::{assess, compare, output, stability, sweep, VehicleSource};

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use roadtrain::driver::{PathFollower, ReferencePoint, SpeedControl};
use roadtrain::manoeuvre;
use roadtrain::measure::assessment::{plan, AssessSettings, Direction};
use roadtrain::measure::rules::{RuleSet, Rules};
use roadtrain::number::short;
use roadtrain::sim::{output_columns, simulate_streaming, Inputs, Method, Settings};
use roadtrain::trajectory::StopReason;
use roadtrain::vehicle::{self, presets, Combination, Side};

/// Planar dynamics of multi-unit road trains: drive a combination, get its time histories.
#[derive(Parser)]
#[command(name = "roadtrain", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Drive a vehicle through a standard manoeuvre (--manoeuvre) or an open-loop steer input,
    /// and write the time histories as CSV (and its events beside it).
    Simulate(Box<SimulateArgs>),
    /// List the manoeuvres of the catalogue with their parameters, units and defaults.
    Manoeuvres,
    /// Assess a vehicle: run the manoeuvres the PBS, EU and ISO measures need, print the
    /// measures with their limits and levels, and write summary.json, the time histories,
    /// report.html and the swept paths into a directory.
    Assess {
        /// Preset name or path to a vehicle TOML file [default: the EMS preset].
        vehicle: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "assessment")]
        out: PathBuf,
        #[command(flatten)]
        judge: JudgeArgs,
        /// Re-run the assessment recorded in a summary.json: its vehicle text and settings
        /// (no vehicle and no settings flags with it).
        #[arg(long, value_name = "SUMMARY_JSON", conflicts_with = "vehicle")]
        replay: Option<PathBuf>,
    },
    /// The PBS longitudinal standards of a vehicle with a powertrain, by simulation:
    /// startability, gradeability A and B, acceleration capability, with their PBS levels
    /// (docs/measures.md); writes them as JSON with --out.
    Longitudinal {
        /// Preset name or path to a vehicle TOML file [default: the EMS preset].
        vehicle: Option<String>,
        /// The road's peak friction [-] (0.8: the dry sealed road; the Swedish draft asks for
        /// startability on μ = 0.35). Every tyre realises its friction_coefficient × μ / 0.8.
        #[arg(long, allow_negative_numbers = true, default_value_t = roadtrain::DRY_ROAD_FRICTION)]
        mu: f64,
        /// JSON file for the results.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Linear stability of a vehicle: modes of straight running against speed (with the
    /// hinge that dominates each), the critical speed, rearward amplification against steer
    /// frequency and the steady-state gains; writes eigenvalues.csv, frequency-response.csv,
    /// stability.json and SVG plots into a directory.
    Stability {
        /// Preset name or path to a vehicle TOML file [default: the EMS preset].
        vehicle: Option<String>,
        /// Speeds FROM:TO:STEP [km/h], inclusive.
        #[arg(long, default_value = "20:140:5")]
        speeds: String,
        /// Speed of the frequency response and the steady-state gains [km/h] (ISO 14791: 80).
        #[arg(long, allow_negative_numbers = true, default_value_t = 80.0)]
        response_speed: f64,
        /// Linearise about steady turns at this lateral acceleration of the towing unit
        /// [m/s², positive left] instead of straight running.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        ay: f64,
        /// Output directory.
        #[arg(long, default_value = "stability")]
        out: PathBuf,
    },
    /// Sweep vehicle-file fields over grids (every combination a case), vary each by ±10 % one
    /// at a time (--sensitivity) or draw them (--sample N); run a manoeuvre or the assessment
    /// per case, in parallel, and write the measures as CSV with plots (docs/sweeps.md).
    Sweep {
        /// Preset name or path to a vehicle TOML file [default: the EMS preset].
        vehicle: Option<String>,
        /// KEY=FROM:TO:STEP or KEY=V1,V2,… (KEY alone with --sensitivity; KEY=uniform:LOW:HIGH
        /// or KEY=normal:MEAN:SD with --sample); repeatable. Keys address any numeric field:
        /// `units.dolly.axles[0].x_m`, `units.truck.mass_kg`.
        #[arg(long = "vary", required = true)]
        vary: Vec<String>,
        /// Run this manoeuvre per case (see `roadtrain manoeuvres`).
        #[arg(long, conflicts_with = "assess", required_unless_present = "assess")]
        manoeuvre: Option<String>,
        /// Manoeuvre parameter KEY=VALUE (repeatable).
        #[arg(long = "set")]
        set: Vec<String>,
        /// Run the whole assessment per case.
        #[arg(long)]
        assess: bool,
        /// One-at-a-time sensitivity: the base vehicle and each key at −10 % and +10 %.
        #[arg(long)]
        sensitivity: bool,
        /// A sampled design of N cases instead of the grid (Monte Carlo).
        #[arg(long, conflicts_with = "sensitivity")]
        sample: Option<usize>,
        /// Seed of the sampled design: the same seed gives the same cases.
        #[arg(long, default_value_t = 1, requires = "sample")]
        seed: u64,
        /// How the sample is drawn: lhs (Latin hypercube) or random.
        #[arg(long, default_value = "lhs", requires = "sample")]
        design: String,
        /// Run only shard K of N (every N-th case from case K − 1); merge the shards' CSVs.
        #[arg(long)]
        shard: Option<String>,
        /// Format of the cases' table (parquet needs the `parquet` cargo feature).
        #[arg(long, value_enum, default_value = "csv")]
        format: TableFormat,
        /// Output directory.
        #[arg(long, default_value = "sweep")]
        out: PathBuf,
    },
    /// Assess several vehicles and put them side by side: the measures table on the terminal,
    /// compare.csv, and compare.html with the swept paths overlaid and a bar chart of each
    /// measure against its limit.
    Compare {
        /// Presets or vehicle TOML files (two or more; `all` for every shipped layout).
        #[arg(required = true)]
        vehicles: Vec<String>,
        /// Output directory.
        #[arg(long, default_value = "comparison")]
        out: PathBuf,
        #[command(flatten)]
        judge: JudgeArgs,
    },
    /// Pack a vehicle as an FMI Co-Simulation FMU (2.0 or 3.0) for Linux x86-64: the vehicle
    /// file travels inside as a resource, so a changed vehicle needs a new FMU
    /// (docs/cosimulation.md).
    Fmu {
        /// Preset name or path to a vehicle TOML file [default: the EMS preset].
        vehicle: Option<String>,
        /// FMI version: 2 or 3.
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
        fmi: u8,
        /// The FMU binary (libroadtrain_fmu.so) [default: beside this program, as
        /// `cargo build --release -p roadtrain-fmu` leaves it].
        #[arg(long)]
        binary: Option<PathBuf>,
        /// Output file.
        #[arg(long, default_value = "roadtrain.fmu")]
        out: PathBuf,
    },
    /// Drive one path of a scene (GeoJSON: kerbs, obstacles, overrun areas and paths) with one
    /// or more vehicles and check every clearance of their tyre and body envelopes; ranks the
    /// vehicles and writes drive.json, conflicts.geojson and the time histories into a
    /// directory (docs/scenes.md).
    Drive {
        /// The scene file: GeoJSON (.geojson, .json) or OpenDRIVE (.xodr).
        scene: PathBuf,
        /// Id of the GeoJSON scene's path to follow; for an OpenDRIVE scene the route
        /// `X1,Y1:X2,Y2` [m] along the driving lanes from one point to another.
        #[arg(long, allow_hyphen_values = true)]
        path: String,
        /// Presets or vehicle TOML files; `all` for every shipped layout [default: the EMS
        /// preset].
        vehicles: Vec<String>,
        /// Speed held along the path [km/h]; with --lateral-acceleration the most the driver
        /// goes.
        #[arg(long, allow_negative_numbers = true, default_value_t = 10.0)]
        speed: f64,
        /// Slow down for curves: keep the lateral acceleration at most this [m/s²] (a
        /// comfortable driver: 1–2), braking before them at --deceleration and speeding up
        /// after them at 0.5 m/s² [default: --speed all the way].
        #[arg(long, allow_negative_numbers = true)]
        lateral_acceleration: Option<f64>,
        /// Deceleration before curves with --lateral-acceleration [m/s²].
        #[arg(long, allow_negative_numbers = true, default_value_t = 1.0)]
        deceleration: f64,
        /// The point of the towing unit that follows the path [default: steer-axle].
        #[arg(long, value_enum)]
        reference: Option<ReferenceArg>,
        /// Back along the path: it is the last unit's effective axle's, in its
        /// direction of travel, and the reversing driver follows it (docs/driver.md); the
        /// vehicle starts facing against the path's first direction.
        #[arg(long)]
        reverse: bool,
        /// Also write each vehicle's time history (`<vehicle>.csv`, every column; about 6 MB
        /// per minute of driving).
        #[arg(long)]
        histories: bool,
        /// Output directory.
        #[arg(long, default_value = "drive")]
        out: PathBuf,
    },
    /// Reversing limits of a vehicle: each hinge's jackknife (critical) angle at a steering
    /// lock and the tightest path radius its last axle can back along steadily
    /// (docs/driver.md, Jackknife limits).
    Jackknife {
        /// Vehicle file or preset name [default: the EMS preset].
        vehicle: Option<String>,
        /// Steering lock, road-wheel angle of the kinematic bicycle [°].
        #[arg(long, default_value_t = 45.0)]
        lock_deg: f64,
    },
    /// The tyre inspector: for every axle of a vehicle (or a bare .tir file), what its tyre
    /// realises on the road — peak |F_x|/F_z and |F_y|/F_z over the whole slip curves, the
    /// slips at the peaks, locked-wheel friction, the values at 10° and 30°, stiffnesses and
    /// relaxation lengths — at its static load and at FNOMIN; with --out the curves as CSV
    /// and SVG (docs/vehicle-format.md, "Road friction").
    Tyre {
        /// Preset name, vehicle TOML file or a Magic Formula .tir file [default: the EMS preset].
        vehicle: Option<String>,
        /// The road's peak friction [-] (a vehicle's tyres only; a .tir file is shown on its own
        /// test surface) [default: 0.8, the dry road].
        #[arg(long, allow_negative_numbers = true)]
        mu: Option<f64>,
        /// Also report every axle at these multiples of its static load [-], comma-separated
        /// (0.05–5; e.g. 2.4 for a dolly axle a stop pitches onto): a load-sensitive tyre
        /// realises another friction there (a vehicle's tyres only).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        load_factor: Vec<f64>,
        /// Print the reports as JSON (a list of objects, one per axle and load) instead of
        /// the table.
        #[arg(long)]
        json: bool,
        /// Directory for the curves: F_x(κ), F_y(α), M_z(α) at 0.5, 1 and 1.5 × the static
        /// load and the combined-slip envelope, per axle, as CSV and SVG.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// List the shipped presets, one line each.
    Presets,
    /// Print a preset's TOML (copy it to make your own vehicle file).
    Preset {
        /// Preset name (see `roadtrain presets`).
        name: String,
    },
}

/// How an assessment is run and judged.
#[derive(clap::Args)]
struct JudgeArgs {
    /// Rule set the measures are judged by: `pbs` (Australian PBS levels 1–4), `nordic-draft`
    /// (the Swedish draft requirements) or `eu` (the EU turning circle) [default: pbs].
    #[arg(long, value_parser = rules_parser())]
    rules: Option<RuleSet>,
    /// PBS level 1–4 the assessment aims at: level-graded measures pass when they meet it
    /// [default: the best level each meets].
    #[arg(long, allow_negative_numbers = true)]
    level: Option<i64>,
    /// The road's peak friction for every manoeuvre [-]: every tyre realises its
    /// friction_coefficient × μ / 0.8 (the presets' tyres: μ) [default: 0.8, the dry road].
    #[arg(long, allow_negative_numbers = true)]
    mu: Option<f64>,
    /// Which way the turns go; `both` runs each manoeuvre both ways and keeps the worse
    /// [default: left].
    #[arg(long, value_parser = direction_parser())]
    direction: Option<Direction>,
}

/// `--rules`: the rule sets' names, as clap lists them.
fn rules_parser() -> impl clap::builder::TypedValueParser<Value = RuleSet> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(RuleSet::ALL.map(RuleSet::name))
        .map(|s| RuleSet::parse(&s).expect("one of the listed names"))
}

/// `--direction`: the directions' names, as clap lists them.
fn direction_parser() -> impl clap::builder::TypedValueParser<Value = Direction> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(Direction::ALL.map(Direction::name))
        .map(|s| Direction::parse(&s).expect("one of the listed names"))
}

impl JudgeArgs {
    /// Whether any setting was given.
    fn any(&self) -> bool {
        self.rules.is_some()
            || self.level.is_some()
            || self.mu.is_some()
            || self.direction.is_some()
    }

    /// The settings, validated.
    fn settings(&self) -> Result<AssessSettings> {
        let level = match self.level {
            None => None,
            // Rules::new checks 1–4; here only what a u8 cannot hold.
            Some(l) => Some(
                u8::try_from(l)
                    .map_err(|_| anyhow::anyhow!("--level {l}: PBS levels are 1, 2, 3 and 4"))?,
            ),
        };
        let rules =
            Rules::new(self.rules.unwrap_or_default(), level).map_err(anyhow::Error::msg)?;
        let mu = match self.mu {
            None => roadtrain::DRY_ROAD_FRICTION,
            Some(m) => within("--mu", m, roadtrain::ROAD_FRICTION_RANGE, "")?,
        };
        Ok(AssessSettings {
            rules,
            mu,
            direction: self.direction.unwrap_or_default(),
        })
    }
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum MethodArg {
    /// Adaptive Dormand–Prince 5(4).
    Dp5,
    /// Adaptive linearly implicit Rosenbrock–W ROS34PW2, order 3(2), for stiff runs.
    Ros34pw2,
    /// DP5 until the run proves stiff (DP5's stiffness test), then ROS34PW2.
    Auto,
    /// Fixed-step classic Runge–Kutta (step from --step).
    Rk4,
}

#[derive(Clone, Copy, ValueEnum)]
enum ReferenceArg {
    /// Centre of the steer axle.
    SteerAxle,
    /// Outer edge of the right steer tyre (the outer one in a left turn).
    RightTyreEdge,
    /// Outer edge of the left steer tyre.
    LeftTyreEdge,
    /// Right front corner of the body.
    RightFrontCorner,
    /// Left front corner of the body.
    LeftFrontCorner,
}

#[derive(clap::Args)]
struct SimulateArgs {
    /// Preset name or path to a vehicle TOML file [default: the EMS preset].
    vehicle: Option<String>,
    /// A manoeuvre of the catalogue (see `roadtrain manoeuvres`); replaces --steer, --speed
    /// and --duration.
    #[arg(long)]
    manoeuvre: Option<String>,
    /// Hold an input channel of the stepping simulator from t = 0, NAME=VALUE in SI units
    /// (repeatable; docs/cosimulation.md): e.g. wheel_truck_a1_l_mu_scale=0.2 for ice under
    /// one wheel, wheel_semitrailer_a1_r_brake_torque_n_m=5000, speed_controller_on=0.
    #[arg(long = "input", value_name = "NAME=VALUE")]
    input: Vec<String>,
    /// Set a manoeuvre parameter, KEY=VALUE (repeatable), e.g. --set speed_kmh=80.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Driver road-wheel angle: const:2deg | step:amp=2deg,start=1s |
    /// ramp:amp=5deg,rate=1deg/s,start=1s | sine:amp=2deg,freq=0.4Hz[,start=0s] |
    /// single-sine:amp=1.5deg,freq=0.4Hz,start=1s | file:steer.csv (columns t_s and steer_rad or steer_deg).
    /// [default: const:0deg]
    #[arg(long)]
    steer: Option<String>,
    /// Speed [km/h]: initial speed, and the target the speed controller holds.
    #[arg(long, allow_negative_numbers = true)]
    speed: Option<f64>,
    /// The --steer angles are steering-wheel angles: divide them by this ratio [-] (e.g. 20).
    #[arg(long, allow_negative_numbers = true)]
    steering_ratio: Option<f64>,
    /// Follow a path instead of --steer: a CSV of waypoints (columns x_m, y_m) in the frame
    /// where the reference point starts at (0, 0) heading along +x.
    #[arg(long)]
    path: Option<PathBuf>,
    /// The point that follows --path [default: steer-axle].
    #[arg(long, value_enum)]
    reference: Option<ReferenceArg>,
    /// Roll freely from --speed instead of holding it (no drive force).
    #[arg(long)]
    free_rolling: bool,
    /// Simulated time [s] [default with a manoeuvre: the manoeuvre's].
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Output sample interval [s].
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.01)]
    dt: f64,
    /// Only the columns whose names match one of these globs (`*`, `?`, `[…]`), comma
    /// separated, e.g. `phi*,unit2_*`; `t_s` is always written first [default: every column].
    #[arg(long)]
    columns: Option<String>,
    /// Time stepper [default: the manoeuvre's — ros34pw2 at rtol 1e-5 with steps up to 0.2 s
    /// for the two walking-speed turns (pbs-low-speed-turn, eu-turning-circle), where it is
    /// measured faster, dp5 otherwise].
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// RK4 step [s] (1e-5 … 0.05) [default: 0.001].
    #[arg(long, allow_negative_numbers = true)]
    step: Option<f64>,
    /// Relative tolerance of the adaptive methods (1e-12 … 0.1) [default: the manoeuvre's
    /// when its own method runs, else 1e-6].
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance of the adaptive methods (1e-14 … 1) [default: the manoeuvre's when
    /// its own method runs, else 1e-8].
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
    /// Articulation angle that ends the run as a jackknife [deg].
    #[arg(long, allow_negative_numbers = true, default_value_t = 90.0)]
    jackknife_deg: f64,
    /// The road's peak friction [-] (0.8: the dry sealed road; 0.35: snow). Every tyre
    /// realises its friction_coefficient × μ / 0.8 at its static load (the presets' tyres: μ)
    /// [default: a manoeuvre's `mu`, else 0.8].
    #[arg(long, allow_negative_numbers = true)]
    mu: Option<f64>,
    /// Brake application TARGET:LEVEL@START[/RAMP], repeatable: TARGET = all | towing |
    /// trailer | UNIT[.aK] with an optional -left / -right; LEVEL = 0.4g | 3m/s2 | 8000Nm (per
    /// hub) | lock. The driver leaves the throttle from the first brake start.
    /// Examples: all:0.4g@2s, trailer-left:0.2g@1s/0.5s, truck.a2:lock@3s.
    #[arg(long)]
    brake: Vec<String>,
    /// Road grade, rising positive: a percentage (`6`, `-4%`) or a CSV profile against
    /// station (columns `station_m`, `slope_pct`; along --path, or the world x-axis)
    /// [default: the manoeuvre's `grade_pct`, else level].
    #[arg(long, allow_hyphen_values = true)]
    grade: Option<String>,
    /// Road cross-slope, falling to the right positive: a percentage or a CSV profile as for
    /// --grade [default: the manoeuvre's `cross_slope_pct`, else level].
    #[arg(long, allow_hyphen_values = true)]
    cross_slope: Option<String>,
    /// Drive through the vehicle file's powertrain (engine torque curve, clutch, gears,
    /// shifts) instead of putting the speed controller's force on the driven hubs directly.
    #[arg(long)]
    powertrain: bool,
    /// Anti-lock braking on the axles fitted with it (the vehicle file's `abs`, default every
    /// braked axle) [default: the manoeuvre's `abs`, else off: braked wheels may lock].
    #[arg(long)]
    abs: bool,
    /// Output CSV file.
    #[arg(long)]
    out: PathBuf,
    /// Also write the run as an animated plan (SVG, plays in a browser or as an image): the
    /// bodies moving over the path of the driver's reference point.
    #[arg(long)]
    animation: Option<PathBuf>,
}

/// Exit status of a run that diverged, or of an assessment or comparison with a manoeuvre that
/// did not complete.
const INCOMPLETE: u8 = 3;

fn main() -> ExitCode {
    let cli = Cli::parse();
    output::on_signal_clean_up();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Fmu {
            vehicle,
            fmi,
            binary,
            out,
        } => fmu_command(vehicle.as_deref(), fmi, binary, &out),
        Command::Drive {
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
        } => {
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
                &scene, path, &vehicles, speed, comfort, reference, reverse, histories, &out,
            )
        }
        Command::Jackknife { vehicle, lock_deg } => jackknife_command(vehicle.as_deref(), lock_deg),
        Command::Tyre {
            vehicle,
            mu,
            load_factor,
            json,
            out,
        } => tyre_command(vehicle.as_deref(), mu, &load_factor, json, out.as_deref()),
        Command::Presets => {
            for p in presets::PRESETS {
                let default = if p.name == presets::DEFAULT {
                    " (default)"
                } else {
                    ""
                };
                say(&format!("{:<30} {}{default}\n", p.name, p.summary))?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Preset { name } => match presets::find(&name) {
            Some(p) => {
                say(p.toml)?;
                Ok(ExitCode::SUCCESS)
            }
            None => bail!("no preset `{name}` (see `roadtrain presets`)"),
        },
        Command::Simulate(args) => simulate_command(*args),
        Command::Longitudinal { vehicle, mu, out } => {
            longitudinal_command(vehicle.as_deref(), mu, out.as_deref())
        }
        Command::Assess {
            vehicle,
            out,
            judge,
            replay,
        } => {
            let (source, settings) = match &replay {
                Some(summary) => {
                    if judge.any() {
                        bail!("--replay takes the settings recorded in `{}`: give no --rules, --level, --mu or --direction with it", summary.display());
                    }
                    replayed(summary)?
                }
                None => (VehicleSource::open(vehicle.as_deref())?, judge.settings()?),
            };
            let c = source.build(&source.text)?;
            warn_about(&c);
            let start = std::time::Instant::now();
            let dir = output::OutDir::create(&out)?;
            let record = assess::Record::new(&source.file, &source.text, settings);
            let bar = progress(
                plan(&record.settings).len(),
                "{spinner} {msg:<22} [{bar:30}] {pos}/{len} manoeuvres, {elapsed}",
            );
            bar.set_message(c.name.clone());
            let assessed = assess::run(&c, record, &|| bar.inc(1));
            bar.finish_and_clear();
            let assessed = assessed?;
            if let Err(e) = &assessed.study {
                eprintln!("warning: no stability study for {}: {e}", c.name);
            }
            assessed.write(dir.path())?;
            dir.commit()?;
            let a = &assessed.assessment;
            say(&assess::table(a))?;
            eprintln!(
                "{}: assessed in {:.1} s; summary.json, report.html, time histories and swept paths in {}",
                c.name,
                start.elapsed().as_secs_f64(),
                out.display()
            );
            if !a.complete() {
                eprintln!("error: the assessment is incomplete: some manoeuvres did not complete, so their measures have no value and no verdict");
                return Ok(ExitCode::from(INCOMPLETE));
            }
            if a.implausible() {
                eprintln!("error: a measure lies beyond its physical bound (see the table): a data or model error, not a verdict");
                return Ok(ExitCode::from(INCOMPLETE));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Stability {
            vehicle,
            speeds,
            response_speed,
            ay,
            out,
        } => {
            let c = load_vehicle(vehicle.as_deref())?;
            let speeds = stability::parse_speeds(&speeds)?;
            let response_speed = positive("--response-speed", response_speed)?;
            if !ay.is_finite() {
                bail!("--ay = {ay} must be a number (m/s²)");
            }
            let start = std::time::Instant::now();
            let s = stability::study(&c, &speeds, response_speed, ay).with_context(|| {
                format!(
                    "the stability study of `{}` ({}) failed",
                    c.name,
                    vehicle.as_deref().unwrap_or(presets::DEFAULT)
                )
            })?;
            let dir = output::OutDir::create(&out)?;
            stability::write(&c, &s, dir.path())?;
            dir.commit()?;
            say(&stability::table(&c, &s))?;
            eprintln!(
                "{}: {} speeds analysed in {:.1} s; eigenvalues.csv, frequency-response.csv, stability.json and plots in {}",
                c.name,
                speeds.len(),
                start.elapsed().as_secs_f64(),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Sweep {
            vehicle,
            vary,
            manoeuvre,
            set,
            assess,
            sensitivity,
            sample,
            seed,
            design,
            shard,
            format,
            out,
        } => {
            let source = VehicleSource::open(vehicle.as_deref())?;
            warn_about(&source.build(&source.text)?);
            let (vary, design) = match sample {
                Some(n) => {
                    let how = roadtrain::sample::Design::parse(&design)
                        .with_context(|| format!("--design `{design}`: expected lhs or random"))?;
                    let draws = vary
                        .iter()
                        .map(|v| roadtrain::sample::Draw::parse(v))
                        .collect::<Result<Vec<_>, _>>()?;
                    let cases = roadtrain::sample::sample(&draws, n, seed, how)?;
                    (
                        roadtrain::sample::as_vary(&draws, &cases),
                        sweep::Cases::Listed(cases),
                    )
                }
                None => (
                    vary.iter()
                        .map(|v| {
                            if sensitivity && !v.contains('=') {
                                Ok(roadtrain::sweep::Vary {
                                    key: v.trim().to_string(),
                                    values: Vec::new(),
                                })
                            } else {
                                Ok(roadtrain::sweep::Vary::parse(v)?)
                            }
                        })
                        .collect::<Result<Vec<_>>>()?,
                    if sensitivity {
                        sweep::Cases::Sensitivity
                    } else {
                        sweep::Cases::Grid
                    },
                ),
            };
            let job = match (manoeuvre, assess) {
                (Some(name), false) => {
                    if manoeuvre::find(&name).is_none() {
                        bail!("no manoeuvre `{name}` (see `roadtrain manoeuvres`)");
                    }
                    roadtrain::sweep::Job::Manoeuvre {
                        name,
                        sets: set
                            .iter()
                            .map(|kv| spec::key_value(kv))
                            .collect::<Result<Vec<_>>>()?,
                    }
                }
                _ => {
                    if !set.is_empty() {
                        bail!("--set applies to a --manoeuvre");
                    }
                    roadtrain::sweep::Job::Assess
                }
            };
            let shard = shard.as_deref().map(sweep::parse_shard).transpose()?;
            if sensitivity && shard.is_some() {
                bail!("--sensitivity runs 2 cases per key: it does not take --shard");
            }
            let start = std::time::Instant::now();
            let plan = sweep::Plan {
                source: &source,
                vary,
                job,
                design,
                shard,
                format: match format {
                    TableFormat::Csv => sweep::Format::Csv,
                    TableFormat::Parquet => sweep::Format::Parquet,
                },
            };
            let bar = progress(
                plan.cases()?.len(),
                "{spinner} [{bar:30}] {pos}/{len} cases, {elapsed}, eta {eta}",
            );
            let tick = || bar.inc(1);
            // Shards write their one file each into a shared directory; a whole sweep swaps
            // its directory in at the end.
            let summary = if plan.shard.is_some() {
                sweep::sweep(&plan, &out, &tick)
            } else {
                output::OutDir::create(&out).and_then(|dir| {
                    let summary = sweep::sweep(&plan, dir.path(), &tick)?;
                    dir.commit()?;
                    Ok(summary)
                })
            };
            bar.finish_and_clear();
            let outcome = summary?;
            eprintln!(
                "{} in {} ({:.1} s)",
                outcome.summary,
                out.display(),
                start.elapsed().as_secs_f64()
            );
            if outcome.run > 0 && outcome.failed == outcome.run {
                eprintln!(
                    "error: every case failed (the table's status column says why): no result"
                );
                return Ok(ExitCode::from(3));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare {
            vehicles,
            out,
            judge,
        } => {
            let settings = judge.settings()?;
            let names: Vec<String> = if vehicles.len() == 1 && vehicles[0] == "all" {
                all_presets()
            } else {
                vehicles
            };
            if names.len() < 2 {
                bail!("compare needs two or more vehicles (or `all`)");
            }
            let vehicles = names
                .iter()
                .map(|n| Ok((n.clone(), load_vehicle(Some(n))?)))
                .collect::<Result<Vec<_>>>()?;
            let start = std::time::Instant::now();
            let entries = compare::run(&vehicles, &settings)?;
            let dir = output::OutDir::create(&out)?;
            compare::write(&entries, dir.path())?;
            dir.commit()?;
            say(&compare::table(&entries))?;
            eprintln!(
                "{} vehicles assessed in {:.1} s; compare.csv and compare.html in {}",
                entries.len(),
                start.elapsed().as_secs_f64(),
                out.display()
            );
            let incomplete: Vec<&str> = entries
                .iter()
                .filter(|e| !e.assessment.complete())
                .map(|e| e.label.as_str())
                .collect();
            if !incomplete.is_empty() {
                eprintln!(
                    "error: incomplete assessments (a manoeuvre did not complete): {}",
                    incomplete.join(", ")
                );
                return Ok(ExitCode::from(INCOMPLETE));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Manoeuvres => {
            let mut text = String::new();
            for m in manoeuvre::CATALOGUE {
                text.push_str(&format!("{}\n    {}\n", m.name, m.summary));
                for p in m.all_params() {
                    text.push_str(&format!(
                        "    {:<16} {:>8} {:<5} {}\n",
                        p.key,
                        format!("{}", p.default),
                        p.unit,
                        p.doc
                    ));
                }
                text.push('\n');
            }
            text.push_str("Defaults marked [M] are from memory of the standard, not confirmed: set them with --set KEY=VALUE.\n");
            say(&text)?;
            Ok(ExitCode::SUCCESS)
        }
    }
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

/// File format of the sweep's table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum TableFormat {
    /// Comma-separated text.
    Csv,
    /// Apache Parquet (needs the `parquet` cargo feature).
    Parquet,
}

/// A progress bar on standard error for `n` units of work.
fn progress(n: usize, template: &str) -> ProgressBar {
    ProgressBar::new(n as u64).with_style(
        ProgressStyle::with_template(template)
            .expect("valid template")
            .progress_chars("=> "),
    )
}

/// Writes `text` to standard output; a closed pipe or a full disk is an error, not a panic.
fn say(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .context("cannot write to standard output")
}

/// The vehicle text and settings recorded in an assessment's summary.json; tyre files are
/// looked up beside it, then among the shipped ones.
fn replayed(summary: &Path) -> Result<(VehicleSource, AssessSettings)> {
    let text = text::read(summary)?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("`{}` is not JSON", summary.display()))?;
    let field = |path: &[&str]| -> Result<&serde_json::Value> {
        path.iter().try_fold(&v, |v, k| v.get(k)).ok_or_else(|| {
            anyhow::anyhow!(
                "`{}`: no `{}`: not the summary.json of `roadtrain assess` 0.1 or later",
                summary.display(),
                path.join(".")
            )
        })
    };
    let string = |path: &[&str]| -> Result<String> {
        field(path)?.as_str().map(str::to_string).ok_or_else(|| {
            anyhow::anyhow!(
                "`{}`: `{}` must be a string",
                summary.display(),
                path.join(".")
            )
        })
    };
    let bad = |what: String| anyhow::anyhow!("`{}`: {what}", summary.display());
    // The record's integrity: written by roadtrain, its vehicle text the one it hashed.
    if string(&["program", "name"])? != "roadtrain" {
        return Err(bad(
            "program.name must be \"roadtrain\": not a roadtrain record".into(),
        ));
    }
    let version = string(&["program", "version"])?;
    let text = string(&["vehicle_file", "text"])?;
    let recorded = string(&["vehicle_file", "sha256"])?;
    let actual = roadtrain_report::assess::sha256_hex(&text);
    if recorded != actual {
        return Err(bad(format!(
            "vehicle_file.sha256 is {recorded}, but the SHA-256 of vehicle_file.text is {actual}: \
             the vehicle text was changed after the run, or the hash was; refusing to replay it"
        )));
    }
    if version != env!("CARGO_PKG_VERSION") {
        eprintln!(
            "warning: `{}` was written by roadtrain {version}; this is {}: results may differ",
            summary.display(),
            env!("CARGO_PKG_VERSION")
        );
    }
    let rules = string(&["settings", "rules"])?;
    let direction = string(&["settings", "direction"])?;
    // Settings typed as summary.json writes them, range-checked against their members.
    let level = match field(&["settings", "level"])? {
        serde_json::Value::Null => None,
        v => Some(v.as_u64().filter(|l| (1..=4).contains(l)).ok_or_else(|| {
            bad(format!(
                "settings.level = {v}: must be null or a PBS level 1, 2, 3 or 4"
            ))
        })? as i64),
    };
    let (lo, hi) = roadtrain::ROAD_FRICTION_RANGE;
    let mu = match field(&["settings", "mu"])? {
        v @ serde_json::Value::Number(_) => {
            let m = v.as_f64().unwrap_or(f64::NAN);
            if !(lo..=hi).contains(&m) {
                return Err(bad(format!(
                    "settings.mu = {v}: the road's friction must lie within {lo} … {hi}"
                )));
            }
            Some(m)
        }
        v => {
            return Err(bad(format!(
                "settings.mu = {v}: must be a number, the road's friction"
            )))
        }
    };
    let judge = JudgeArgs {
        rules: Some(
            RuleSet::parse(&rules)
                .ok_or_else(|| bad(format!("settings.rules = `{rules}` is not a rule set")))?,
        ),
        level,
        mu,
        direction: Some(Direction::parse(&direction).ok_or_else(|| {
            bad(format!(
                "settings.direction = `{direction}` is not left, right or both"
            ))
        })?),
    };
    let source = VehicleSource {
        text,
        file: string(&["vehicle_file", "file"])?,
        dir: Some(summary.parent().unwrap_or(Path::new(".")).to_path_buf()),
    };
    Ok((source, judge.settings()?))
}

/// The follower's point for `--reference` (the steer axle's centre by default).
fn reference_point(arg: Option<ReferenceArg>) -> ReferencePoint {
    match arg.unwrap_or(ReferenceArg::SteerAxle) {
        ReferenceArg::SteerAxle => ReferencePoint::SteerAxleCentre,
        ReferenceArg::RightTyreEdge => ReferencePoint::OuterSteerTyreEdge { side: Side::Right },
        ReferenceArg::LeftTyreEdge => ReferencePoint::OuterSteerTyreEdge { side: Side::Left },
        ReferenceArg::RightFrontCorner => ReferencePoint::OuterFrontCorner { side: Side::Right },
        ReferenceArg::LeftFrontCorner => ReferencePoint::OuterFrontCorner { side: Side::Left },
    }
}

/// The shipped layouts `all` stands for (every preset but the test fixture).
fn all_presets() -> Vec<String> {
    presets::PRESETS
        .iter()
        .filter(|p| p.name != "seed-fixture")
        .map(|p| p.name.to_string())
        .collect()
}

/// An OpenDRIVE route's `--path`: `X1,Y1:X2,Y2` \[m\], from and to.
fn route_ends(spec: &str) -> Result<((f64, f64), (f64, f64))> {
    let bad = || {
        anyhow::anyhow!(
            "--path `{spec}`: an OpenDRIVE scene's path is a route `X1,Y1:X2,Y2` [m] from one \
             point to another"
        )
    };
    let point = |t: &str| -> Result<(f64, f64)> {
        let (x, y) = t.split_once(',').ok_or_else(bad)?;
        let (x, y): (f64, f64) = (
            x.trim().parse().map_err(|_| bad())?,
            y.trim().parse().map_err(|_| bad())?,
        );
        if x.is_finite() && y.is_finite() {
            Ok((x, y))
        } else {
            Err(bad())
        }
    };
    let (a, b) = spec.split_once(':').ok_or_else(bad)?;
    Ok((point(a)?, point(b)?))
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
    roadtrain_report::drive::write(dir.path(), &name, &scene, &spec, &entries, histories)?;
    dir.commit()?;
    say(&roadtrain_report::drive::table(&entries))?;
    eprintln!(
        "{} vehicle(s) driven along `{}` in {:.1} s; drive.json, conflicts.geojson and drive.html in {}",
        entries.len(),
        spec.path,
        start.elapsed().as_secs_f64(),
        out.display()
    );
    let incomplete = entries
        .iter()
        .any(|e| e.drive.as_ref().is_ok_and(|d| !d.completed()));
    Ok(if incomplete {
        eprintln!("some runs did not complete: they have no verdict");
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}

/// A preset name or a path to a TOML file; what the loader found unusual is printed as
/// warnings.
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

fn tyre_command(
    vehicle: Option<&str>,
    mu: Option<f64>,
    load_factors: &[f64],
    json: bool,
    out: Option<&Path>,
) -> Result<ExitCode> {
    use roadtrain::tyre::{inspect, MagicFormula};
    use roadtrain_report::tyre as report;
    let (reports, drawn) = match vehicle.filter(|v| v.to_ascii_lowercase().ends_with(".tir")) {
        Some(file) => {
            if mu.is_some() {
                bail!("--mu applies to a vehicle's tyres: a .tir file is shown on its own test surface");
            }
            if !load_factors.is_empty() {
                bail!("--load-factor applies to a vehicle's tyres (multiples of their static loads): a .tir file is shown at its FNOMIN");
            }
            let text =
                std::fs::read_to_string(file).with_context(|| format!("cannot read `{file}`"))?;
            let mf = MagicFormula::from_tir(&text).map_err(|e| match e.line {
                Some(l) => anyhow::anyhow!("{file}:{l}: {}", e.message),
                None => anyhow::anyhow!("{file}: {}", e.message),
            })?;
            let drawn = report::drawn("file", &mf, mf.c.FNOMIN, 1.0);
            (vec![inspect::inspect_file(&mf)], vec![drawn])
        }
        None => {
            let c = load_vehicle(vehicle)?;
            let mu = match mu {
                Some(m) => within("--mu", m, roadtrain::ROAD_FRICTION_RANGE, "")?,
                None => roadtrain::DRY_ROAD_FRICTION,
            };
            for &k in load_factors {
                within("--load-factor", k, (0.05, 5.0), "")?;
            }
            let scale = mu / roadtrain::DRY_ROAD_FRICTION;
            let drawn = inspect::axle_tyres(&c)
                .iter()
                .map(|a| report::drawn(&a.name(), a.tyre, a.static_load, scale))
                .collect();
            (inspect::inspect_at(&c, mu, load_factors), drawn)
        }
    };
    if let Some(dir) = out {
        let d = output::OutDir::create(dir)?;
        report::write(&drawn, d.path())?;
        d.commit()?;
    }
    if json {
        say(&report::json(&reports)?)?;
        say("\n")?;
    } else {
        say(&report::table(&reports))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn load_vehicle(arg: Option<&str>) -> Result<Combination> {
    let source = VehicleSource::open(arg)?;
    let c = source.build(&source.text)?;
    warn_about(&c);
    Ok(c)
}

/// Prints the loader's warnings about `c`.
fn warn_about(c: &Combination) {
    for w in &c.warnings {
        eprintln!("warning: {w}");
    }
}

/// The largest FMU binary packed \[bytes\] (the release build is about 5 MB).
const MAX_FMU_BINARY: u64 = 256 << 20;

/// The FMU binary at `path`: a regular file, at most [`MAX_FMU_BINARY`], an ELF shared object.
fn fmu_binary(path: &Path) -> Result<Vec<u8>> {
    let meta = std::fs::metadata(path)
        .with_context(|| format!("cannot read the FMU binary `{}`", path.display()))?;
    if !meta.is_file() {
        bail!(
            "--binary `{}` is not a regular file (a device, FIFO or directory): name the built libroadtrain_fmu.so",
            path.display()
        );
    }
    if meta.len() > MAX_FMU_BINARY {
        bail!(
            "--binary `{}` is {} MB: an FMU binary is at most {} MB",
            path.display(),
            meta.len() >> 20,
            MAX_FMU_BINARY >> 20
        );
    }
    let bytes = std::fs::read(path)
        .with_context(|| format!("cannot read the FMU binary `{}`", path.display()))?;
    // ELF, 64-bit, shared object (e_type 3 at byte 16, little-endian).
    if !(bytes.len() > 18 && bytes.starts_with(b"\x7fELF") && bytes[4] == 2 && bytes[16] == 3) {
        bail!(
            "--binary `{}` is not a 64-bit ELF shared object: name the built libroadtrain_fmu.so",
            path.display()
        );
    }
    Ok(bytes)
}

/// `roadtrain fmu`: packs the vehicle, its tyre files and the FMU binary.
fn fmu_command(
    vehicle: Option<&str>,
    fmi: u8,
    binary: Option<PathBuf>,
    out: &Path,
) -> Result<ExitCode> {
    use roadtrain_fmu::description::Version;
    let source = VehicleSource::open(vehicle)?;
    // Every tyre file the vehicle names goes into the FMU's resources with it.
    let tyres = std::cell::RefCell::new(Vec::<(String, String)>::new());
    let c = vehicle::from_toml_with(&source.text, &source.file, &|f| {
        let t = source.tyre(f)?;
        let name = Path::new(f)
            .file_name()
            .map_or(f.to_string(), |n| n.to_string_lossy().into_owned());
        tyres.borrow_mut().push((name, t.clone()));
        Ok(t)
    })?;
    warn_about(&c);
    let mut tyre_files = tyres.into_inner();
    tyre_files.sort();
    tyre_files.dedup();
    // A vehicle whose tyre file is named with a directory reads it by its bare name inside.
    let text = tyre_files.iter().fold(source.text.clone(), |t, (name, _)| {
        t.replace(&format!("tyres/{name}"), name)
    });
    let binary = match binary {
        Some(b) => b,
        None => {
            let exe = std::env::current_exe().context("cannot locate this program")?;
            let dir = exe.parent().unwrap_or(Path::new("."));
            [dir.join("libroadtrain_fmu.so"), dir.join("deps/libroadtrain_fmu.so")]
                .into_iter()
                .find(|p| p.exists())
                .with_context(|| {
                    format!(
                        "no FMU binary libroadtrain_fmu.so beside `{}`: build it with `cargo build --release -p roadtrain-fmu`, or name it with --binary",
                        exe.display()
                    )
                })?
        }
    };
    let bytes = fmu_binary(&binary)?;
    // The target checked before any work: only a regular file is replaced.
    output::check_outputs(&[out])?;
    let date = chrono::Utc::now().format("%Y-%m-%dT%H:%M:%SZ").to_string();
    let contents = roadtrain_fmu::package::Contents {
        version: if fmi == 3 {
            Version::Fmi3
        } else {
            Version::Fmi2
        },
        vehicle_text: &text,
        tyre_files,
        binary: &bytes,
        date: &date,
    };
    let archive = roadtrain_fmu::package::bytes(&contents).map_err(anyhow::Error::msg)?;
    output::write_with(out, |f| {
        use std::io::Write;
        f.write_all(&archive)?;
        Ok(())
    })?;
    say(&format!(
        "{}: FMI {fmi}.0 co-simulation FMU in {}\n",
        c.name,
        out.display()
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// `roadtrain longitudinal`: the four searches, a table with the PBS levels, JSON on request.
fn longitudinal_command(vehicle: Option<&str>, mu: f64, out: Option<&Path>) -> Result<ExitCode> {
    use roadtrain::measure::levels;
    use roadtrain::measure::longitudinal;
    let c = load_vehicle(vehicle)?;
    let mu = within("--mu", mu, roadtrain::ROAD_FRICTION_RANGE, "")?;
    // The four searches side by side (each is sequential).
    let ((start, a), (b, acceleration)) = rayon::join(
        || {
            rayon::join(
                || longitudinal::startability(&c, mu),
                || longitudinal::gradeability_a(&c, mu),
            )
        },
        || {
            rayon::join(
                || longitudinal::gradeability_b(&c, mu),
                || longitudinal::acceleration_time(&c, mu),
            )
        },
    );
    let failed = |e: longitudinal::LongitudinalError| anyhow::anyhow!("{}: {e}", c.name);
    let l = longitudinal::Longitudinal {
        startability: start.map_err(failed)?,
        gradeability_a: a.map_err(failed)?,
        gradeability_b: b.map_err(failed)?,
        acceleration: acceleration.map_err(failed)?,
        mu,
    };
    let rows = [
        (
            "startability",
            "startability",
            100.0 * l.startability.value,
            "%",
            l.startability.at_least,
            levels::STARTABILITY.judge(l.startability.value),
        ),
        (
            "gradeability_a",
            "gradeability A",
            100.0 * l.gradeability_a.value,
            "%",
            l.gradeability_a.at_least,
            levels::GRADEABILITY_A.judge(l.gradeability_a.value),
        ),
        (
            "gradeability_b",
            "gradeability B (1 %)",
            3.6 * l.gradeability_b.value,
            "km/h",
            l.gradeability_b.at_least,
            levels::GRADEABILITY_B.judge(l.gradeability_b.value),
        ),
        (
            "acceleration_capability",
            "acceleration, 100 m",
            l.acceleration,
            "s",
            false,
            levels::ACCELERATION_CAPABILITY.judge(l.acceleration),
        ),
    ];
    let mut text = format!("{} on a road of friction {}:\n", c.name, short(mu));
    let mut json = serde_json::Map::new();
    for (id, name, value, unit, at_least, verdict) in &rows {
        let level = verdict
            .level
            .map_or("no PBS level".to_string(), |k| format!("PBS level {k}"));
        let bound = if *at_least { "≥ " } else { "" };
        text.push_str(&format!(
            "  {name:<22} {bound}{value:8.2} {unit:<5} {level}\n"
        ));
        json.insert(
            id.to_string(),
            serde_json::json!({
                "value": value,
                "unit": unit,
                "at_least": at_least,
                "pbs_level": verdict.level,
            }),
        );
    }
    json.insert("mu".into(), serde_json::json!(mu));
    json.insert("vehicle".into(), serde_json::json!(c.name));
    if let Some(path) = out {
        output::write_text(path, &serde_json::to_string_pretty(&json)?)?;
    }
    say(&text)?;
    Ok(ExitCode::SUCCESS)
}

/// Inputs and settings of an open-loop run from --steer, --speed, --duration.
fn open_loop_run(a: &SimulateArgs, combination: &Combination) -> Result<(Inputs, Settings)> {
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

/// Simulated time a run may ask for \[s\].
const MAX_DURATION: (f64, f64) = (1e-3, 1e4);
/// Samples a run may write.
const MAX_SAMPLES: f64 = 1e6;

fn positive(what: &str, v: f64) -> Result<f64> {
    if !(v.is_finite() && v > 0.0) {
        bail!("{what} = {} must be a positive number", short(v));
    }
    Ok(v)
}

/// `v` if it lies within `lo … hi` (in `unit`).
fn within(what: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64> {
    if !(v.is_finite() && (lo..=hi).contains(&v)) {
        let range = format!("{} … {} {unit}", short(lo), short(hi));
        bail!(
            "{what} = {}: must lie within {}",
            short(v),
            range.trim_end()
        );
    }
    Ok(v)
}

fn simulate_command(a: SimulateArgs) -> Result<ExitCode> {
    let combination = load_vehicle(a.vehicle.as_deref())?;
    let (inputs, mut settings) = match &a.manoeuvre {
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
            let sets = a
                .set
                .iter()
                .map(|kv| spec::key_value(kv))
                .collect::<Result<Vec<_>>>()?;
            let run = m.prepare(&combination, &m.values(&sets)?)?;
            (run.inputs, run.settings)
        }
        None => {
            if !a.set.is_empty() {
                bail!("--set applies to a --manoeuvre");
            }
            open_loop_run(&a, &combination)?
        }
    };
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
    let own = match settings.method {
        Method::Auto { .. } => MethodArg::Auto,
        Method::Rosenbrock { .. } => MethodArg::Ros34pw2,
        Method::Rk4 { .. } => MethodArg::Rk4,
        Method::DormandPrince { .. } => MethodArg::Dp5,
    };
    let method = a.method.unwrap_or(own);
    // The run's own error control (a manoeuvre's, or the defaults) unless another method is
    // asked for: then that method at the default tolerances and step limit.
    let (own_rtol, own_atol, h_max) = match settings.method {
        Method::DormandPrince { rtol, atol, h_max }
        | Method::Auto { rtol, atol, h_max }
        | Method::Rosenbrock { rtol, atol, h_max }
            if method == own =>
        {
            (rtol, atol, h_max)
        }
        _ => (1e-6, 1e-8, 0.05),
    };
    settings.method = match method {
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
    };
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
    let mut inputs = inputs;
    if let Some(g) = &a.grade {
        inputs.road.grade = spec::slope(g, "--grade")?;
    }
    if let Some(q) = &a.cross_slope {
        inputs.road.cross_slope = spec::slope(q, "--cross-slope")?;
    }
    for b in &a.brake {
        inputs.brakes.push(spec::brake(b, &combination)?);
    }
    let channels = a
        .input
        .iter()
        .map(|kv| spec::input_value(kv))
        .collect::<Result<Vec<_>>>()?;
    // Checked before anything is written: a bad channel leaves no file.
    if !channels.is_empty() {
        let mut probe =
            roadtrain::simulator::Simulator::with_inputs(&combination, &inputs, &settings)
                .map_err(|e| anyhow::anyhow!("--input: {e}"))?;
        for (name, value) in &channels {
            probe
                .set_input(name, *value)
                .map_err(|e| anyhow::anyhow!("--input: {e}"))?;
        }
    }
    // The samples go to the file as the run goes: memory does not grow with the duration.
    let columns = output_columns(&combination, &inputs, &settings);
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
    output::write_with(&a.out, |file| {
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
            simulate_streaming(&combination, &inputs, &settings, &mut sink)
        } else {
            roadtrain::simulator::simulate_with_channels(
                &combination,
                &inputs,
                &settings,
                &channels,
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
    output::write_events(&events, &trajectory)?;
    // The streamed run kept no samples: for the animation and a reversing run's measures,
    // the same run again in memory (bit-identical).
    let kept = (a.animation.is_some() || (inputs.reverse.is_some() && channels.is_empty()))
        .then(|| roadtrain::sim::simulate(&combination, &inputs, &settings));
    if let (Some(path), Some(t)) = (&a.animation, &kept) {
        let title = format!(
            "{}, {} ({:.1} s)",
            combination.name,
            a.manoeuvre.as_deref().unwrap_or("simulate"),
            t.stop_time
        );
        output::write_text(
            path,
            &roadtrain_report::animation::animated_plan(&combination, t, &title, 720.0),
        )?;
    }
    // Measures only from a run that completed.
    let completed = kept
        .as_ref()
        .filter(|t| t.stop == roadtrain::trajectory::StopReason::EndTime);
    if let (Some(_), Some(t)) = (&inputs.reverse, &kept) {
        if completed.is_none() {
            eprintln!(
                "reversing: no measures, the run did not complete ({} at t = {:.2} s)",
                t.stop, t.stop_time
            );
        }
    }
    if let (Some(law), Some(t)) = (&inputs.reverse, completed) {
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
            let g = roadtrain::measure::Geometry::new(&combination, t);
            let (width, _) = roadtrain::measure::reversing::road_width(&g);
            let heading = t.get("unit0_heading_rad");
            eprintln!(
                "turning round: the bodies sweep a straight road {width:.2} m wide; the towing unit turned {:.1}°",
                (heading[heading.len() - 1] - heading[0]).to_degrees()
            );
        }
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
