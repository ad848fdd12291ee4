//! What the subcommands share: the assessment's settings flags, the stepper and reference
//! point choices, the terminal (progress bars, standard output), loading vehicles, range
//! checks, and the exit statuses.

use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use roadtrain::driver::ReferencePoint;
use roadtrain::measure::assessment::{AssessSettings, Direction};
use roadtrain::measure::rules::{RuleSet, Rules};
use roadtrain::number::short;
use roadtrain::vehicle::spec::WheelModel;
use roadtrain::vehicle::{presets, Combination, Side};
use roadtrain_report::VehicleSource;

// Exit statuses, the same for every subcommand (README, "Exit status"): 0 the work was done
// (a verdict may be FAIL), 1 an error (bad input, a file that cannot be read or written), 2 a
// usage error (clap's), 3 something did not complete, 4 a FAIL under --strict, 130 interrupted.

/// Exit status of a run that did not complete (diverged, used up its step budget), of an
/// assessment, comparison or drive with a run that did not complete or a measure beyond its
/// physical bound, and of a sweep whose every case failed.
pub const INCOMPLETE: u8 = 3;

/// Exit status with `--strict` of an assessment, comparison or drive with a FAIL verdict (a
/// measure beyond its limit, a vehicle that does not fit the scene).
pub const FAILED_VERDICT: u8 = 4;

/// The exit status of a command whose work was done and whose verdicts FAIL for `failing`
/// (measures, vehicles): [`FAILED_VERDICT`] with `--strict` (`failing` named on standard
/// error), success otherwise.
pub fn verdict_status(strict: bool, failing: &[&str]) -> ExitCode {
    if strict && !failing.is_empty() {
        eprintln!("FAIL (--strict): {}", failing.join(", "));
        return ExitCode::from(FAILED_VERDICT);
    }
    ExitCode::SUCCESS
}

/// How an assessment is run and judged.
#[derive(clap::Args)]
pub struct JudgeArgs {
    /// Rule set the measures are judged by: `pbs` (Australian PBS levels 1–4), `nordic-draft`
    /// (the Swedish draft requirements) or `eu` (the EU turning circle) [default: pbs].
    #[arg(long, value_parser = rules_parser())]
    pub rules: Option<RuleSet>,
    /// PBS level 1–4 the assessment aims at: level-graded measures pass when they meet it
    /// [default: the best level each meets].
    #[arg(long, allow_negative_numbers = true)]
    pub level: Option<i64>,
    /// The road's peak friction for every manoeuvre [-]: every tyre realises its
    /// friction_coefficient × μ / 0.8 (the presets' tyres: μ) [default: 0.8, the dry road].
    #[arg(long, allow_negative_numbers = true)]
    pub mu: Option<f64>,
    /// Which way the turns go; `both` runs each manoeuvre both ways and keeps the worse
    /// [default: left].
    #[arg(long, value_parser = direction_parser())]
    pub direction: Option<Direction>,
    /// Wheel model: `dynamic` (spinning wheels) or `quasi-static` (no spin, each hub's slip
    /// from its torque balance: for screening, on the manoeuvres at speed it speeds up; the
    /// braking tests and the longitudinal searches keep the spinning wheels they need, the
    /// walking-speed turns and TASP the ones that run them faster) [default: dynamic].
    #[arg(long, value_parser = ["dynamic", "quasi-static"])]
    pub wheels: Option<String>,
}

/// `--rules`: the rule sets' names, as clap lists them.
pub fn rules_parser() -> impl clap::builder::TypedValueParser<Value = RuleSet> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(RuleSet::ALL.map(RuleSet::name))
        .map(|s| RuleSet::parse(&s).expect("one of the listed names"))
}

/// `--direction`: the directions' names, as clap lists them.
pub fn direction_parser() -> impl clap::builder::TypedValueParser<Value = Direction> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(Direction::ALL.map(Direction::name))
        .map(|s| Direction::parse(&s).expect("one of the listed names"))
}

impl JudgeArgs {
    /// Whether any setting was given.
    pub fn any(&self) -> bool {
        self.rules.is_some()
            || self.level.is_some()
            || self.mu.is_some()
            || self.direction.is_some()
            || self.wheels.is_some()
    }

    /// The settings, validated.
    pub fn settings(&self) -> Result<AssessSettings> {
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
        let wheels = match self.wheels.as_deref() {
            None => WheelModel::Dynamic,
            Some(w) => WheelModel::parse(w).map_err(|e| anyhow::anyhow!("--wheels {e}"))?,
        };
        Ok(AssessSettings {
            rules,
            mu,
            direction: self.direction.unwrap_or_default(),
            wheels,
        })
    }
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
pub enum MethodArg {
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
pub enum ReferenceArg {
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

/// The follower's point for `--reference` (the steer axle's centre by default).
pub fn reference_point(arg: Option<ReferenceArg>) -> ReferencePoint {
    match arg.unwrap_or(ReferenceArg::SteerAxle) {
        ReferenceArg::SteerAxle => ReferencePoint::SteerAxleCentre,
        ReferenceArg::RightTyreEdge => ReferencePoint::OuterSteerTyreEdge { side: Side::Right },
        ReferenceArg::LeftTyreEdge => ReferencePoint::OuterSteerTyreEdge { side: Side::Left },
        ReferenceArg::RightFrontCorner => ReferencePoint::OuterFrontCorner { side: Side::Right },
        ReferenceArg::LeftFrontCorner => ReferencePoint::OuterFrontCorner { side: Side::Left },
    }
}

/// File format of the sweep's table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    /// Comma-separated text.
    Csv,
    /// Apache Parquet (needs the `parquet` cargo feature).
    Parquet,
}

/// A progress bar on standard error for `n` units of work.
pub fn progress(n: usize, template: &str) -> ProgressBar {
    ProgressBar::new(n as u64).with_style(
        ProgressStyle::with_template(template)
            .expect("valid template")
            .progress_chars("=> "),
    )
}

/// Writes `text` to standard output; a closed pipe or a full disk is an error, not a panic.
pub fn say(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .context("cannot write to standard output")
}

/// The shipped layouts `all` stands for (every preset but the test fixture).
pub fn all_presets() -> Vec<String> {
    presets::PRESETS
        .iter()
        .filter(|p| p.name != "seed-fixture")
        .map(|p| p.name.to_string())
        .collect()
}

/// A preset name or a path to a TOML file; what the loader found unusual is printed as
/// warnings.
pub fn load_vehicle(arg: Option<&str>) -> Result<Combination> {
    let source = VehicleSource::open(arg)?;
    let c = source.build(&source.text)?;
    warn_about(&c);
    Ok(c)
}

/// Prints the loader's warnings about `c`.
pub fn warn_about(c: &Combination) {
    for w in &c.warnings {
        eprintln!("warning: {w}");
    }
}

/// `v` if it lies within `lo … hi` (in `unit`).
pub fn within(what: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64> {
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
