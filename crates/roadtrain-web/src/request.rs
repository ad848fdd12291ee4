//! What the page asks for, as JSON: a vehicle (a preset, or a file's text with the tyre files
//! it names), the assessment's settings, and a drive along a scene's path. Each is checked
//! with the rules the command line applies, in the page's own words.

use std::collections::BTreeMap;

use anyhow::{bail, Result};
use roadtrain::measure::assessment::{AssessSettings, Direction};
use roadtrain::measure::rules::{RuleSet, Rules};
use roadtrain::vehicle::{self, presets, Combination};
use serde::Deserialize;

/// A vehicle: a shipped preset by name, or a vehicle file's name and text with the tyre
/// files (`.tir`) the user loaded beside it, by the names the file gives them.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged, deny_unknown_fields)]
pub enum VehicleRequest {
    /// A shipped preset.
    Preset {
        /// Its name (`roadtrain presets`).
        preset: String,
    },
    /// A vehicle file the user loaded.
    File {
        /// The file's name, for messages (`my-truck.toml`).
        file: String,
        /// Its TOML text.
        text: String,
        /// Tyre files by name: looked up before the shipped ones.
        #[serde(default)]
        tyres: BTreeMap<String, String>,
    },
}

/// A vehicle as the page gave it: its file name, its text and the tyre files beside it.
pub struct Source {
    /// The file's name (`presets/NAME.toml` for a preset).
    pub file: String,
    /// Its TOML text.
    pub text: String,
    /// The user's tyre files by name.
    pub tyres: BTreeMap<String, String>,
    /// The name it is listed under in a drive's ranking (the preset's, or the file's).
    pub label: String,
}

impl VehicleRequest {
    /// The vehicle's source: its text and tyre files.
    pub fn source(&self) -> Result<Source> {
        match self {
            VehicleRequest::Preset { preset } => match presets::find(preset) {
                Some(p) => Ok(Source {
                    file: format!("presets/{}.toml", p.name),
                    text: p.toml.to_string(),
                    tyres: BTreeMap::new(),
                    label: p.name.to_string(),
                }),
                None => bail!(
                    "`{preset}` is not a preset; the presets are {}",
                    presets::PRESETS
                        .iter()
                        .map(|p| p.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            },
            VehicleRequest::File { file, text, tyres } => Ok(Source {
                file: file.clone(),
                text: text.clone(),
                tyres: tyres.clone(),
                label: file.trim_end_matches(".toml").to_string(),
            }),
        }
    }
}

impl Source {
    /// The combination its text describes: the library's own checks, with its messages (file,
    /// line, field, rule) as they are.
    pub fn build(&self) -> Result<Combination> {
        let tyre = |name: &str| -> std::result::Result<String, String> {
            match self.tyres.get(name) {
                Some(text) => Ok(text.clone()),
                None => presets::tyre_file(name).map(str::to_string).ok_or_else(|| {
                    format!("no tyre file `{name}`: load it beside the vehicle file (none of the shipped tyres has that name)")
                }),
            }
        };
        Ok(vehicle::from_toml_with(&self.text, &self.file, &tyre)?)
    }
}

/// The assessment's settings as the page sends them; every field may be left out.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingsRequest {
    /// `pbs`, `nordic-draft` or `eu` \[default: pbs\].
    pub rules: Option<String>,
    /// The PBS level 1–4 aimed at \[default: the best level each measure meets\].
    pub level: Option<u8>,
    /// The road's peak friction \[-\] \[default: 0.8, the dry road\].
    pub mu: Option<f64>,
    /// `left`, `right` or `both` \[default: left\].
    pub direction: Option<String>,
}

impl SettingsRequest {
    /// The settings, checked as the command line checks `--rules`, `--level`, `--mu` and
    /// `--direction`.
    pub fn settings(&self) -> Result<AssessSettings> {
        let set = match &self.rules {
            None => RuleSet::default(),
            Some(name) => RuleSet::parse(name).ok_or_else(|| {
                anyhow::anyhow!(
                    "rules `{name}`: the rule sets are {}",
                    RuleSet::ALL.map(RuleSet::name).join(", ")
                )
            })?,
        };
        let rules = Rules::new(set, self.level).map_err(anyhow::Error::msg)?;
        let mu = self.mu.unwrap_or(roadtrain::DRY_ROAD_FRICTION);
        let (lo, hi) = roadtrain::ROAD_FRICTION_RANGE;
        if !(lo..=hi).contains(&mu) {
            bail!("road friction μ = {mu}: it must be from {lo} to {hi}");
        }
        let direction = match &self.direction {
            None => Direction::default(),
            Some(name) => Direction::parse(name).ok_or_else(|| {
                anyhow::anyhow!(
                    "direction `{name}`: the directions are {}",
                    Direction::ALL.map(Direction::name).join(", ")
                )
            })?,
        };
        Ok(AssessSettings {
            rules,
            mu,
            direction,
            ..AssessSettings::default()
        })
    }
}

/// An assessment or a single manoeuvre's run.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRequest {
    /// The vehicle.
    pub vehicle: VehicleRequest,
    /// The settings.
    #[serde(default)]
    pub settings: SettingsRequest,
    /// A catalogue manoeuvre's id: only its run (none: the whole assessment).
    pub manoeuvre: Option<String>,
    /// When it runs (RFC 3339, UTC: the browser's clock), for the record.
    pub date: String,
}

/// A scene file: its name (`.xodr` for OpenDRIVE, else GeoJSON) and text.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneRequest {
    /// The file's name.
    pub file: String,
    /// Its text.
    pub text: String,
}

impl SceneRequest {
    /// Whether the file is OpenDRIVE (by its extension, as the command line decides).
    pub fn is_opendrive(&self) -> bool {
        self.file.to_ascii_lowercase().ends_with(".xodr")
    }
}

/// A drive of several vehicles along one path of a scene.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveRequest {
    /// The scene.
    pub scene: SceneRequest,
    /// The GeoJSON path's id, or for OpenDRIVE the route `X1,Y1:X2,Y2` \[m\]; with
    /// `waypoints`, the name of the path they make.
    pub path: String,
    /// Waypoints clicked onto the scene, in driving order (scene metres, X east, Y north):
    /// the path driven, through them, instead of one of the file's.
    #[serde(default)]
    pub waypoints: Option<Vec<[f64; 2]>>,
    /// With waypoints on an OpenDRIVE scene: the route `X1,Y1:X2,Y2` \[m\] its roads were read
    /// along (the reader needs one).
    #[serde(default)]
    pub route: Option<String>,
    /// The vehicles, in the order given.
    pub vehicles: Vec<VehicleRequest>,
    /// The speed held \[km/h\] \[default: 10\].
    pub speed_kmh: Option<f64>,
    /// Back along the path.
    #[serde(default)]
    pub reverse: bool,
}

/// An OpenDRIVE route `X1,Y1:X2,Y2` \[m\]: its two ends.
pub fn route_ends(spec: &str) -> Result<((f64, f64), (f64, f64))> {
    roadtrain::scene::opendrive::route_ends(spec).ok_or_else(|| {
        anyhow::anyhow!(
            "path `{spec}`: an OpenDRIVE scene's path is a route `X1,Y1:X2,Y2` [m] from one point to another"
        )
    })
}

/// Parses a request of type `T` from the page's JSON, naming what is wrong.
pub fn parse<T: serde::de::DeserializeOwned>(what: &str, json: &str) -> Result<T> {
    let de = &mut serde_json::Deserializer::from_str(json);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let at = e.path().to_string();
        anyhow::anyhow!("the {what} request, at `{at}`: {}", e.inner())
    })
}
