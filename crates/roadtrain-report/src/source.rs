//! Where a vehicle comes from: a preset or a file, its text, the name it is reported under and
//! where its tyre files are found. The command line and the Python package open vehicles the
//! same way, so their messages and their sweeps' varied copies agree.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use roadtrain::vehicle::{self, presets, Combination};

use crate::text;

/// A vehicle file's text, the name it is reported under, and the directory its tyre files
/// are looked up in first (none for a preset).
#[derive(Debug, Clone)]
pub struct VehicleSource {
    /// The TOML text.
    pub text: String,
    /// File name for messages (`presets/NAME.toml` for a preset).
    pub file: String,
    /// The directory its tyre files are looked up in first (none for a preset).
    pub dir: Option<PathBuf>,
}

impl VehicleSource {
    /// A preset name or a path to a TOML file [default: the EMS preset].
    pub fn open(arg: Option<&str>) -> Result<Self> {
        let name = arg.unwrap_or(presets::DEFAULT);
        if let Some(p) = presets::find(name) {
            return Ok(VehicleSource {
                text: p.toml.to_string(),
                file: format!("presets/{}.toml", p.name),
                dir: None,
            });
        }
        let path = Path::new(name);
        if !path.exists() {
            bail!("`{name}` is neither a preset (see `roadtrain presets`) nor a file");
        }
        let text = text::read(path)?;
        Ok(VehicleSource {
            text,
            file: name.to_string(),
            dir: Some(path.parent().unwrap_or(Path::new(".")).to_path_buf()),
        })
    }

    /// The text of a tyre file named in the vehicle file: beside the vehicle file, else a
    /// shipped one.
    pub fn tyre(&self, file: &str) -> std::result::Result<String, String> {
        if let Some(dir) = &self.dir {
            let p = dir.join(file);
            if p.exists() {
                return text::read(&p).map_err(|e| format!("{e:#}"));
            }
        }
        presets::tyre_file(file)
            .map(str::to_string)
            .ok_or_else(|| match &self.dir {
                Some(dir) => format!(
                    "no file `{}` and no shipped tyre of that name",
                    dir.join(file).display()
                ),
                None => format!("no shipped tyre file `{file}`"),
            })
    }

    /// Builds the combination from `text` (the file's text, or a varied copy of it).
    pub fn build(&self, text: &str) -> Result<Combination> {
        Ok(vehicle::from_toml_with(text, &self.file, &|f| {
            self.tyre(f)
        })?)
    }
}
