//! Packs an FMU: `modelDescription.xml`, the binary for each platform (Linux x86-64, Windows
//! x86-64) and the vehicle file (and any tyre files it names) as resources. The binary is the
//! same for every vehicle: it reads its vehicle from the resources when instantiated, and the
//! instantiation token ties the two.

use std::io::Write as _;
use std::path::Path;

use zip::write::SimpleFileOptions;

use crate::description::{model_description, Header, Interfaces, Version, MODEL_IDENTIFIER};
use crate::instance::{
    combination, probe, read_manoeuvre, token_with, MANOEUVRE_FILE, VEHICLE_FILE,
};
use crate::variables::variables;

/// What goes into an FMU.
pub struct Contents<'a> {
    /// FMI version.
    pub version: Version,
    /// The interfaces: Co-Simulation, Model Exchange or both.
    pub interfaces: Interfaces,
    /// The packed manoeuvre's text ([`crate::instance::manoeuvre_text`]), if any: the FMU
    /// drives it (its driver, speed program and brakes) under the inputs.
    pub manoeuvre: Option<String>,
    /// The vehicle file's text.
    pub vehicle_text: &'a str,
    /// Tyre files it names that are not shipped with roadtrain: name, text.
    pub tyre_files: Vec<(String, String)>,
    /// The FMU binaries, one per platform (`libroadtrain_fmu.so`, `roadtrain_fmu.dll`).
    pub binaries: Vec<(Platform, &'a [u8])>,
    /// Generation date and time, ISO 8601.
    pub date: &'a str,
}

/// A platform an FMU carries a binary for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Platform {
    /// Linux on x86-64: an ELF shared object.
    Linux64,
    /// Windows on x86-64: a PE DLL (cross-built with the `x86_64-pc-windows-gnu` target).
    Win64,
}

impl Platform {
    /// Every platform, in the order of `--platform`'s list.
    pub const ALL: [Platform; 2] = [Platform::Linux64, Platform::Win64];

    /// Its name on the command line: FMI 2's name of its binaries directory.
    pub fn name(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
        }
    }

    /// The platform named `name` (`linux64`, `win64`).
    pub fn parse(name: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The directory of its binary inside the FMU (FMI 2.0 §2.4.4, FMI 3.0 §2.5.1.1).
    pub fn dir(self, version: Version) -> &'static str {
        match (self, version) {
            (Platform::Linux64, Version::Fmi2) => "binaries/linux64",
            (Platform::Linux64, Version::Fmi3) => "binaries/x86_64-linux",
            (Platform::Win64, Version::Fmi2) => "binaries/win64",
            (Platform::Win64, Version::Fmi3) => "binaries/x86_64-windows",
        }
    }

    /// The extension of its shared libraries.
    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
        }
    }

    /// The platform whose shared library `bytes` are: a 64-bit ELF shared object, or a PE
    /// DLL for x86-64; `None` for anything else.
    pub fn of_binary(bytes: &[u8]) -> Option<Platform> {
        // ELF, 64-bit, shared object (e_type 3 at byte 16, little-endian).
        if bytes.len() > 18 && bytes.starts_with(b"\x7fELF") && bytes[4] == 2 && bytes[16] == 3 {
            return Some(Platform::Linux64);
        }
        // PE: "MZ", the PE header's offset at 0x3C, "PE\0\0", machine 0x8664 (x86-64), and the
        // DLL flag (0x2000) in the characteristics.
        let u16_at = |k: usize| Some(u16::from_le_bytes([*bytes.get(k)?, *bytes.get(k + 1)?]));
        let pe = u32::from_le_bytes(bytes.get(0x3C..0x40)?.try_into().ok()?) as usize;
        let is_pe = bytes.starts_with(b"MZ") && bytes.get(pe..pe + 4) == Some(b"PE\0\0");
        if is_pe && u16_at(pe + 4)? == 0x8664 && u16_at(pe + 22)? & 0x2000 != 0 {
            return Some(Platform::Win64);
        }
        None
    }
}

/// The modelDescription of the FMU of `contents`.
pub fn description_of(contents: &Contents) -> Result<String, String> {
    let dir = tempdir_with(&contents.tyre_files)?;
    let c = combination(contents.vehicle_text, VEHICLE_FILE, dir.path())?;
    let manoeuvre = contents
        .manoeuvre
        .as_deref()
        .map(read_manoeuvre)
        .transpose()?;
    let (probe, settings) = probe(&c, manoeuvre.as_ref())?;
    let (description, stop_time) = match &manoeuvre {
        Some((m, values)) => {
            let run = m.prepare(&c, values).map_err(|e| e.to_string())?;
            (
                format!("{}; driving {}: {}", c.description, m.name, m.summary),
                run.settings.duration,
            )
        }
        None => (c.description.clone(), 10.0),
    };
    let header = Header {
        version: contents.version,
        interfaces: contents.interfaces,
        model_name: &c.name,
        model_description: &description,
        token: &token_with(contents.vehicle_text, contents.manoeuvre.as_deref()),
        date: contents.date,
        stop_time,
    };
    Ok(model_description(
        &header,
        &variables(&probe, settings.as_ref()),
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
    if contents.binaries.is_empty() {
        return Err("an FMU needs at least one binary".into());
    }
    for (platform, binary) in &contents.binaries {
        let dir = platform.dir(contents.version);
        add(
            &format!("{dir}/{MODEL_IDENTIFIER}.{}", platform.extension()),
            binary,
        )?;
    }
    add(
        &format!("resources/{VEHICLE_FILE}"),
        contents.vehicle_text.as_bytes(),
    )?;
    for (name, text) in &contents.tyre_files {
        add(&format!("resources/{name}"), text.as_bytes())?;
    }
    if let Some(m) = &contents.manoeuvre {
        add(&format!("resources/{MANOEUVRE_FILE}"), m.as_bytes())?;
    }
    Ok(z.finish().map_err(|e| e.to_string())?.into_inner())
}
