//! `roadtrain`: the command-line test bench.

mod commands;
mod common;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use roadtrain_report::output;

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
    Simulate(Box<commands::simulate::Args>),
    /// List the manoeuvres of the catalogue with their parameters, units and defaults.
    Manoeuvres,
    /// Assess a vehicle: run the manoeuvres the PBS, EU and ISO measures need, print the
    /// measures with their limits and levels, and write summary.json, the time histories,
    /// report.html and the swept paths into a directory.
    Assess(commands::assess::Args),
    /// The PBS longitudinal standards of a vehicle with a powertrain, by simulation:
    /// startability, gradeability A and B, acceleration capability, with their PBS levels
    /// (docs/measures.md); writes them as JSON with --out.
    Longitudinal(commands::longitudinal::Args),
    /// Linear stability of a vehicle: modes of straight running against speed (with the
    /// hinge that dominates each), the critical speed, rearward amplification against steer
    /// frequency and the steady-state gains; writes eigenvalues.csv, frequency-response.csv,
    /// stability.json and SVG plots into a directory.
    Stability(commands::stability::Args),
    /// Sweep vehicle-file fields over grids (every combination a case), vary each by ±10 % one
    /// at a time (--sensitivity) or draw them (--sample N); run a manoeuvre or the assessment
    /// per case, in parallel, and write the measures as CSV with plots (docs/sweeps.md).
    Sweep(commands::sweep::Args),
    /// Assess several vehicles and put them side by side: the measures table on the terminal,
    /// compare.csv, and compare.html with the swept paths overlaid and a bar chart of each
    /// measure against its limit.
    Compare(commands::compare::Args),
    /// Pack a vehicle as an FMI Co-Simulation FMU (2.0 or 3.0) for Linux and Windows on
    /// x86-64: the vehicle file travels inside as a resource, so a changed vehicle needs a new
    /// FMU (docs/cosimulation.md).
    Fmu(commands::fmu::Args),
    /// Drive one path of a scene (GeoJSON: kerbs, obstacles, overrun areas and paths) with one
    /// or more vehicles and check every clearance of their tyre and body envelopes; ranks the
    /// vehicles and writes drive.json, conflicts.geojson, envelopes.geojson and the time histories into a
    /// directory (docs/scenes.md).
    Drive(commands::drive::Args),
    /// Reversing limits of a vehicle: each hinge's jackknife (critical) angle at a steering
    /// lock and the tightest path radius its last axle can back along steadily
    /// (docs/driver.md, Jackknife limits).
    Jackknife(commands::jackknife::Args),
    /// The static rollover threshold by every method side by side: the simulated tilt table
    /// and the slowly increasing steady turn on the 100 m circle (dynamic roll model),
    /// Winkler's compliant-vehicle formula, the quasi-static estimate and the rigid bound
    /// T/(2h) (docs/measures.md, srt).
    Rollover(commands::rollover::Args),
    /// Write a two-track road profile of an ISO 8608 roughness class as CSV (station_m,
    /// left_m, right_m), the format --road-profile reads; the shipped TASP road is its output
    /// with the defaults (docs/standards.md, TASP).
    RoadProfile(commands::road_profile::Args),
    /// The tyre inspector: for every axle of a vehicle (or a bare .tir file), what its tyre
    /// realises on the road — peak |F_x|/F_z and |F_y|/F_z over the whole slip curves, the
    /// slips at the peaks, locked-wheel friction, the values at 10° and 30°, stiffnesses and
    /// relaxation lengths — at its static load and at FNOMIN; with --out the curves as CSV
    /// and SVG (docs/vehicle-format.md, "Road friction").
    Tyre(commands::tyre::Args),
    /// Serve the built web page (web/dist: the test bench in a browser, docs/web.md) on
    /// 127.0.0.1.
    Web(commands::web::Args),
    /// List the shipped presets, one line each.
    Presets,
    /// Print a preset's TOML (copy it to make your own vehicle file).
    Preset(commands::lists::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    output::on_signal_clean_up();
    let result = run(cli);
    // An interrupt ends the program from its handler, with status 130, once it has cleaned up.
    output::let_an_interrupt_finish();
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Hands the parsed command line to its subcommand.
fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Simulate(a) => commands::simulate::run(*a),
        Command::Manoeuvres => commands::lists::manoeuvres(),
        Command::Assess(a) => commands::assess::run(a),
        Command::Longitudinal(a) => commands::longitudinal::run(a),
        Command::Stability(a) => commands::stability::run(a),
        Command::Sweep(a) => commands::sweep::run(a),
        Command::Compare(a) => commands::compare::run(a),
        Command::Fmu(a) => commands::fmu::run(a),
        Command::Drive(a) => commands::drive::run(a),
        Command::Jackknife(a) => commands::jackknife::run(a),
        Command::Rollover(a) => commands::rollover::run(a),
        Command::RoadProfile(a) => commands::road_profile::run(a),
        Command::Tyre(a) => commands::tyre::run(a),
        Command::Web(a) => commands::web::run(a),
        Command::Presets => commands::lists::presets(),
        Command::Preset(a) => commands::lists::preset(a),
    }
}
