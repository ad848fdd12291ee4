//! `roadtrain fmu`.
//!
//! Pack a vehicle as an FMU (FMI 2.0 or 3.0; Co-Simulation, Model Exchange or both) for Linux
//! and Windows on x86-64: the vehicle file (and a manoeuvre for it to drive) travels inside
//! as a resource, so a changed vehicle needs a new FMU (docs/cosimulation.md).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use roadtrain::vehicle;
use roadtrain_fmu::package::Platform;
use roadtrain_report::{output, VehicleSource};

use crate::common::*;

// The arguments of `roadtrain fmu`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Preset name or path to a vehicle TOML file [default: the EMS preset].
    pub vehicle: Option<String>,
    /// FMI version: 2 or 3.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub fmi: u8,
    /// An FMU binary: libroadtrain_fmu.so (Linux) or roadtrain_fmu.dll (Windows), told apart
    /// by their contents; give it once per platform [default: where cargo leaves them beside
    /// this program: `cargo build --release -p roadtrain-fmu`, and with
    /// `--target x86_64-pc-windows-gnu` for Windows].
    #[arg(long)]
    pub binary: Vec<PathBuf>,
    /// Platforms to pack, comma-separated: linux64, win64 [default: every platform with a
    /// binary].
    #[arg(long, value_delimiter = ',')]
    pub platform: Vec<String>,
    /// The FMU's interfaces: cs (Co-Simulation: the FMU integrates between communication
    /// points), me (Model Exchange: the host's solver integrates its continuous states) or
    /// both.
    #[arg(long, value_enum, default_value_t = FmuKind::Both)]
    pub kind: FmuKind,
    /// A manoeuvre of the catalogue for the FMU to drive: its driver, speed program and
    /// brakes act, the inputs on top of them (see `roadtrain manoeuvres`) [default: straight
    /// running at initial_speed_m_s, steered by the inputs].
    #[arg(long)]
    pub manoeuvre: Option<String>,
    /// Set a parameter of --manoeuvre, KEY=VALUE (repeatable), e.g. --set calibrate=0.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Output file.
    #[arg(long, default_value = "roadtrain.fmu")]
    pub out: PathBuf,
}

/// The interfaces of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FmuKind {
    /// Co-Simulation.
    Cs,
    /// Model Exchange.
    Me,
    /// Both.
    Both,
}

/// Runs `roadtrain fmu`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        vehicle,
        fmi,
        binary,
        platform,
        kind,
        manoeuvre,
        sets,
        out,
    } = a;
    let manoeuvre = match manoeuvre {
        Some(id) => Some(packed_manoeuvre(&id, &sets)?),
        None if !sets.is_empty() => {
            bail!("--set needs --manoeuvre: it sets a manoeuvre's parameter")
        }
        None => None,
    };
    let platforms = platform
        .iter()
        .map(|p| {
            Platform::parse(p.trim()).with_context(|| {
                format!(
                    "--platform `{}`: expected linux64 or win64",
                    roadtrain::number::clip(p, 40)
                )
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let binaries = binaries(&binary, &platforms)?;
    let interfaces = roadtrain_fmu::description::Interfaces {
        co_simulation: kind != FmuKind::Me,
        model_exchange: kind != FmuKind::Cs,
    };
    fmu_command(
        vehicle.as_deref(),
        fmi,
        interfaces,
        manoeuvre,
        &binaries,
        &out,
    )
}

/// The text of the packed manoeuvre `id` with `sets` (`KEY=VALUE`), each checked against the
/// catalogue.
fn packed_manoeuvre(id: &str, sets: &[String]) -> Result<String> {
    let m = roadtrain::manoeuvre::find(id).with_context(|| {
        format!(
            "--manoeuvre `{}`: not a manoeuvre of the catalogue (see `roadtrain manoeuvres`)",
            roadtrain::number::clip(id, 40)
        )
    })?;
    let mut pairs = Vec::new();
    for s in sets {
        let (k, v) = s.split_once('=').with_context(|| {
            format!(
                "--set `{}`: expected KEY=VALUE",
                roadtrain::number::clip(s, 40)
            )
        })?;
        let v: f64 = v.trim().parse().with_context(|| {
            format!(
                "--set `{}`: the value is not a number",
                roadtrain::number::clip(s, 40)
            )
        })?;
        pairs.push((k.trim().to_string(), v));
    }
    m.values(&pairs)
        .map_err(|e| anyhow::anyhow!("--set: {e}"))?;
    Ok(roadtrain_fmu::instance::manoeuvre_text(m.name, &pairs))
}

/// The binaries to pack, one per platform: those given (each identified by its contents),
/// else those found where cargo leaves them; only the `wanted` platforms if any are named,
/// each of which must then have one.
fn binaries(given: &[PathBuf], wanted: &[Platform]) -> Result<Vec<(Platform, PathBuf, Vec<u8>)>> {
    let mut found: Vec<(Platform, PathBuf, Vec<u8>)> = Vec::new();
    let add = |p: PathBuf, found: &mut Vec<(Platform, PathBuf, Vec<u8>)>| -> Result<()> {
        let (platform, bytes) = fmu_binary(&p)?;
        if let Some((_, other, _)) = found.iter().find(|(q, _, _)| *q == platform) {
            bail!(
                "--binary `{}` and `{}` are both {} binaries: give one per platform",
                other.display(),
                p.display(),
                platform.name()
            );
        }
        found.push((platform, p, bytes));
        Ok(())
    };
    if given.is_empty() {
        let exe = std::env::current_exe().context("cannot locate this program")?;
        for p in default_binaries(&exe) {
            if p.exists() {
                add(p, &mut found)?;
            }
        }
        if found.is_empty() {
            bail!(
                "no FMU binary libroadtrain_fmu.so beside `{}`: build it with `cargo build --release -p roadtrain-fmu`, or name it with --binary",
                exe.display()
            );
        }
    } else {
        for p in given {
            add(p.clone(), &mut found)?;
        }
    }
    if !wanted.is_empty() {
        if let Some(missing) = wanted
            .iter()
            .find(|w| !found.iter().any(|(p, _, _)| p == *w))
        {
            bail!(
                "--platform {}: no {} binary (give it with --binary; for win64: cargo build --release -p roadtrain-fmu --target x86_64-pc-windows-gnu)",
                missing.name(),
                missing.name()
            );
        }
        found.retain(|(p, _, _)| wanted.contains(p));
    }
    found.sort_by_key(|(p, _, _)| *p);
    Ok(found)
}

/// Where cargo leaves the FMU binaries of a build whose `roadtrain` is `exe`: the Linux one
/// beside it (or in `deps/`), the Windows one beside it or in the cross target's directory
/// of the same profile (`target/x86_64-pc-windows-gnu/release/`). The first Linux one found
/// is taken.
fn default_binaries(exe: &Path) -> Vec<PathBuf> {
    let dir = exe.parent().unwrap_or(Path::new("."));
    let linux = [
        dir.join("libroadtrain_fmu.so"),
        dir.join("deps/libroadtrain_fmu.so"),
    ]
    .into_iter()
    .find(|p| p.exists());
    let mut out: Vec<PathBuf> = linux.into_iter().collect();
    let mut windows = vec![dir.join("roadtrain_fmu.dll")];
    if let (Some(target), Some(profile)) = (dir.parent(), dir.file_name()) {
        windows.push(
            target
                .join("x86_64-pc-windows-gnu")
                .join(profile)
                .join("roadtrain_fmu.dll"),
        );
    }
    out.extend(windows.into_iter().find(|p| p.exists()));
    out
}

/// The largest FMU binary packed \[bytes\] (the release build is about 5 MB).
const MAX_FMU_BINARY: u64 = 256 << 20;

/// The FMU binary at `path` and its platform: a regular file, at most [`MAX_FMU_BINARY`], a
/// 64-bit ELF shared object or an x86-64 PE DLL.
fn fmu_binary(path: &Path) -> Result<(Platform, Vec<u8>)> {
    let meta = std::fs::metadata(path)
        .with_context(|| format!("cannot read the FMU binary `{}`", path.display()))?;
    if !meta.is_file() {
        bail!(
            "--binary `{}` is not a regular file (a device, FIFO or directory): name the built libroadtrain_fmu.so or roadtrain_fmu.dll",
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
    let platform = Platform::of_binary(&bytes).with_context(|| {
        format!(
            "--binary `{}` is neither a 64-bit ELF shared object nor an x86-64 Windows DLL: name the built libroadtrain_fmu.so or roadtrain_fmu.dll",
            path.display()
        )
    })?;
    Ok((platform, bytes))
}

/// `roadtrain fmu`: packs the vehicle, its tyre files and the FMU binary.
fn fmu_command(
    vehicle: Option<&str>,
    fmi: u8,
    interfaces: roadtrain_fmu::description::Interfaces,
    manoeuvre: Option<String>,
    binaries: &[(Platform, PathBuf, Vec<u8>)],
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
    // The target checked before any work: only a regular file is replaced.
    output::check_outputs(&[out])?;
    let date = chrono::Utc::now().format("%Y-%m-%dT%H:%M:%SZ").to_string();
    let contents = roadtrain_fmu::package::Contents {
        version: if fmi == 3 {
            Version::Fmi3
        } else {
            Version::Fmi2
        },
        interfaces,
        manoeuvre: manoeuvre.clone(),
        vehicle_text: &text,
        tyre_files,
        binaries: binaries
            .iter()
            .map(|(p, _, b)| (*p, b.as_slice()))
            .collect(),
        date: &date,
    };
    let archive = roadtrain_fmu::package::bytes(&contents).map_err(anyhow::Error::msg)?;
    output::write_with(out, |f| {
        use std::io::Write;
        f.write_all(&archive)?;
        Ok(())
    })?;
    let packed: Vec<String> = binaries
        .iter()
        .map(|(p, path, _)| format!("{} ({})", p.name(), path.display()))
        .collect();
    let kind = match (interfaces.co_simulation, interfaces.model_exchange) {
        (true, true) => "co-simulation and model-exchange",
        (false, true) => "model-exchange",
        _ => "co-simulation",
    };
    let driving = manoeuvre
        .as_deref()
        .and_then(|m| m.lines().next())
        .map_or(String::new(), |id| format!(" driving {id}"));
    say(&format!(
        "{}: FMI {fmi}.0 {kind} FMU{driving} in {}, for {}\n",
        c.name,
        out.display(),
        packed.join(", ")
    ))?;
    Ok(ExitCode::SUCCESS)
}
