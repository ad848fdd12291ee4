//! Packs an FMU: `modelDescription.xml`, the binary for Linux x86-64 and the vehicle file (and
//! any tyre files it names) as resources. The binary is the same for every vehicle: it reads
//! its vehicle from the resources when instantiated, and the instantiation token ties the two.

use std::io::Write as _;
use std::path::Path;

use roadtrain::simulator::{Simulator, SimulatorSettings};
use zip::write::SimpleFileOptions;

use crate::description::{model_description, Version, MODEL_IDENTIFIER};
use crate::instance::{combination, token, VEHICLE_FILE};
use crate::variables::{variables, DEFAULT_INITIAL_SPEED};

/// What goes into an FMU.
pub struct Contents<'a> {
    /// FMI version.
    pub version: Version,
    /// The vehicle file's text.
    pub vehicle_text: &'a str,
    /// Tyre files it names that are not shipped with roadtrain: name, text.
    pub tyre_files: Vec<(String, String)>,
    /// The FMU binary (`libroadtrain_fmu.so`).
    pub binary: &'a [u8],
    /// Generation date and time, ISO 8601.
    pub date: &'a str,
}

/// The directory of the binary inside the FMU.
pub fn binary_dir(version: Version) -> &'static str {
    match version {
        Version::Fmi2 => "binaries/linux64",
        Version::Fmi3 => "binaries/x86_64-linux",
    }
}

/// The modelDescription of the FMU of `contents`.
pub fn description_of(contents: &Contents) -> Result<String, String> {
    let dir = tempdir_with(&contents.tyre_files)?;
    let c = combination(contents.vehicle_text, VEHICLE_FILE, dir.path())?;
    let probe = Simulator::new(&c, &SimulatorSettings::new(DEFAULT_INITIAL_SPEED))
        .map_err(|e| e.to_string())?;
    Ok(model_description(
        contents.version,
        &c.name,
        &c.description,
        &token(contents.vehicle_text),
        contents.date,
        &variables(&probe),
    ))
}

/// A scratch directory holding the tyre files, to read the vehicle as the FMU will.
fn tempdir_with(tyres: &[(String, String)]) -> Result<TempDir, String> {
    let dir = TempDir::new()?;
    for (name, text) in tyres {
        std::fs::write(dir.path().join(name), text).map_err(|e| e.to_string())?;
    }
    Ok(dir)
}

/// A scratch directory removed on drop.
struct TempDir(std::path::PathBuf);

impl TempDir {
    fn new() -> Result<TempDir, String> {
        let base = std::env::temp_dir();
        for k in 0..1000u32 {
            let p = base.join(format!("roadtrain-fmu-{}-{k}", std::process::id()));
            if std::fs::create_dir(&p).is_ok() {
                return Ok(TempDir(p));
            }
        }
        Err("cannot create a scratch directory".into())
    }

    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The FMU archive's bytes (a zip: modelDescription.xml, the binary, the vehicle and its tyre
/// files), built in memory so that the caller writes it as any other result (the command line:
/// to a temporary file beside the target, renamed when complete, removed on an error or a
/// signal).
pub fn bytes(contents: &Contents) -> Result<Vec<u8>, String> {
    let description = description_of(contents)?;
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut add = |name: &str, bytes: &[u8]| -> Result<(), String> {
        z.start_file(name, opts).map_err(|e| e.to_string())?;
        z.write_all(bytes).map_err(|e| e.to_string())
    };
    add("modelDescription.xml", description.as_bytes())?;
    add(
        &format!("{}/{MODEL_IDENTIFIER}.so", binary_dir(contents.version)),
        contents.binary,
    )?;
    add(
        &format!("resources/{VEHICLE_FILE}"),
        contents.vehicle_text.as_bytes(),
    )?;
    for (name, text) in &contents.tyre_files {
        add(&format!("resources/{name}"), text.as_bytes())?;
    }
    Ok(z.finish().map_err(|e| e.to_string())?.into_inner())
}
