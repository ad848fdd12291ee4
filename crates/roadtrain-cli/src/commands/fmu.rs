//! `roadtrain fmu`.
//!
//! Pack a vehicle as an FMI Co-Simulation FMU (2.0 or 3.0) for Linux x86-64: the vehicle
//! file travels inside as a resource, so a changed vehicle needs a new FMU
//! (docs/cosimulation.md).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use roadtrain::vehicle;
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
    /// The FMU binary (libroadtrain_fmu.so) [default: beside this program, as
    /// `cargo build --release -p roadtrain-fmu` leaves it].
    #[arg(long)]
    pub binary: Option<PathBuf>,
    /// Output file.
    #[arg(long, default_value = "roadtrain.fmu")]
    pub out: PathBuf,
}

/// Runs `roadtrain fmu`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        vehicle,
        fmi,
        binary,
        out,
    } = a;
    fmu_command(vehicle.as_deref(), fmi, binary, &out)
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
