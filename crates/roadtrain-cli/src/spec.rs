//! Parsing the command line's input specs, with units at the edge: angles `2deg` / `0.03rad`,
//! times `1s` / `500ms`, frequencies `0.4Hz`, rates `5deg/s`.

// Input-driven code: no indexing that can panic on any input (fuzzed: fuzz/).
#![deny(clippy::indexing_slicing)]

use anyhow::{anyhow, bail, Context, Result};
use roadtrain::drive::{BrakeApplication, BrakeLevel, BrakeUnits};
use roadtrain::driver::{Path, SteerInput};
use roadtrain::loads::GRAVITY;
use roadtrain::number::{clip, short};
use roadtrain::road::Profile;
use roadtrain::vehicle::{Combination, Side};

/// Splits `value` into number and unit suffix.
fn number_unit(value: &str) -> Result<(f64, &str)> {
    let value = value.trim();
    let end = value
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .unwrap_or(value.len());
    // An exponent marker directly before a unit letter ("2e" in "2deg") is not part of it.
    let (mut num, mut unit) = value.split_at(end);
    if num.ends_with(['e', 'E']) && !unit.is_empty() {
        num = &value[..end - 1];
        unit = &value[end - 1..];
    }
    let x: f64 = num
        .parse()
        .with_context(|| format!("`{}` does not start with a number", clip(value, 40)))?;
    if !x.is_finite() {
        bail!("`{}` is not a finite number", clip(value, 40));
    }
    Ok((x, unit))
}

/// `x` if it lies within `lo … hi`, else an error quoting `value` and the range in `unit`.
fn bounded(value: &str, x: f64, (lo, hi): (f64, f64), what: &str, unit: &str) -> Result<f64> {
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        bail!(
            "`{}`: {what} must lie within {} … {} {unit}",
            clip(value, 40),
            short(lo),
            short(hi)
        )
    }
}

/// An angle in rad from `2deg` or `0.03rad`: a road-wheel angle within ±90°.
pub fn angle(value: &str) -> Result<f64> {
    let a = match number_unit(value)? {
        (x, "deg") => x.to_radians(),
        (x, "rad") => x,
        (_, u) => bail!(
            "`{}`: an angle needs the unit deg or rad (got `{}`)",
            clip(value, 40),
            clip(u, 40)
        ),
    };
    bounded(value, a.to_degrees(), (-90.0, 90.0), "an angle", "°")?;
    Ok(a)
}

/// A time in s from `1s` or `500ms`, within 0 … 10 000 s.
pub fn time(value: &str) -> Result<f64> {
    let t = match number_unit(value)? {
        (x, "s") => x,
        (x, "ms") => x / 1000.0,
        (_, u) => bail!(
            "`{}`: a time needs the unit s or ms (got `{}`)",
            clip(value, 40),
            clip(u, 40)
        ),
    };
    bounded(value, t, (0.0, 1e4), "a time", "s")
}

/// A frequency in Hz from `0.4Hz`, positive and at most 50 Hz.
pub fn frequency(value: &str) -> Result<f64> {
    match number_unit(value)? {
        (x, "Hz") if x > 0.0 => bounded(value, x, (0.0, 50.0), "a frequency", "Hz"),
        (_, "Hz") => bail!("`{}`: a frequency must be positive", clip(value, 40)),
        (_, u) => bail!(
            "`{}`: a frequency needs the unit Hz (got `{}`)",
            clip(value, 40),
            clip(u, 40)
        ),
    }
}

/// An angular rate in rad/s from `5deg/s` or `0.1rad/s`, positive and at most 1000°/s.
pub fn rate(value: &str) -> Result<f64> {
    let r = match number_unit(value)? {
        (x, "deg/s") => x.to_radians(),
        (x, "rad/s") => x,
        (_, u) => bail!(
            "`{}`: a steer rate needs the unit deg/s or rad/s (got `{}`)",
            clip(value, 40),
            clip(u, 40)
        ),
    };
    if r <= 0.0 {
        bail!("`{}`: a steer rate must be positive", clip(value, 40));
    }
    bounded(value, r.to_degrees(), (0.0, 1000.0), "a steer rate", "°/s")?;
    Ok(r)
}

/// Named parameters `a=1,b=2` of a spec, each used at most once; unknown names are errors.
struct Params<'a> {
    spec: &'a str,
    items: Vec<(&'a str, &'a str)>,
}

impl<'a> Params<'a> {
    fn new(spec: &'a str, body: &'a str, allowed: &[&str]) -> Result<Self> {
        let mut items = Vec::new();
        for part in body.split(',').filter(|p| !p.trim().is_empty()) {
            let (k, v) = part.split_once('=').ok_or_else(|| {
                anyhow!(
                    "steer spec `{}`: `{}` is not name=value",
                    clip(spec, 40),
                    clip(part, 40)
                )
            })?;
            let k = k.trim();
            if !allowed.contains(&k) {
                bail!(
                    "steer spec `{}`: unknown parameter `{}` (expected {})",
                    clip(spec, 40),
                    clip(k, 40),
                    allowed.join(", ")
                );
            }
            items.push((k, v.trim()));
        }
        Ok(Params { spec, items })
    }

    fn get(&self, key: &str) -> Option<&'a str> {
        self.items.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
    }

    fn required(&self, key: &str) -> Result<&'a str> {
        self.get(key)
            .ok_or_else(|| anyhow!("steer spec `{}` needs `{key}=`", clip(self.spec, 40)))
    }

    fn start(&self) -> Result<f64> {
        self.get("start").map_or(Ok(0.0), time)
    }
}

/// Parses a steer spec: `const:2deg`, `step:amp=2deg,start=1s`,
/// `ramp:amp=5deg,rate=1deg/s,start=1s`, `sine:amp=2deg,freq=0.4Hz[,start=1s]`,
/// `single-sine:amp=1.5deg,freq=0.4Hz,start=1s`, `file:steer.csv`.
pub fn steer(spec: &str) -> Result<SteerInput> {
    let (kind, body) = spec.split_once(':').unwrap_or((spec, ""));
    let with = |e: anyhow::Error| e.context(format!("in steer spec `{}`", clip(spec, 40)));
    Ok(match kind {
        "const" => SteerInput::Constant {
            angle: angle(body).map_err(with)?,
        },
        "step" => {
            let p = Params::new(spec, body, &["amp", "start"])?;
            SteerInput::Step {
                angle: angle(p.required("amp")?)?,
                start: p.start()?,
            }
        }
        "ramp" => {
            let p = Params::new(spec, body, &["amp", "rate", "start"])?;
            SteerInput::Ramp {
                angle: angle(p.required("amp")?)?,
                rate: rate(p.required("rate")?)?,
                start: p.start()?,
            }
        }
        "sine" | "single-sine" => {
            let p = Params::new(spec, body, &["amp", "freq", "start"])?;
            let amplitude = angle(p.required("amp")?)?;
            let frequency = frequency(p.required("freq")?)?;
            let start = p.start()?;
            if kind == "sine" {
                SteerInput::Sine {
                    amplitude,
                    frequency,
                    start,
                }
            } else {
                SteerInput::SingleSine {
                    amplitude,
                    frequency,
                    start,
                }
            }
        }
        "file" => steer_table(body)?,
        _ => bail!(
            "steer spec `{}`: unknown kind `{}` (expected const, step, ramp, sine, single-sine or file)",
            clip(spec, 40),
            clip(kind, 40)
        ),
    })
}

/// Reads a steer table: CSV with a header `t_s` and `steer_rad` or `steer_deg`.
fn steer_table(path: &str) -> Result<SteerInput> {
    let text = crate::text::read(std::path::Path::new(path))
        .with_context(|| format!("cannot read steer table `{path}`"))?;
    steer_table_from(&text, path)
}

/// Rows a steer table may have.
pub const MAX_TABLE_ROWS: usize = 100_000;
/// The closest two rows of a steer table may be \[s\] (each row is a breakpoint the
/// integrator steps onto): 1 µs, so an input held between communication points, as a
/// co-simulation master gives it, can be written with its jumps.
pub const MIN_TABLE_STEP: f64 = 1e-6;

/// A steer table from the CSV `text` of the file `path` (for messages).
pub fn steer_table_from(text: &str, path: &str) -> Result<SteerInput> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .with_context(|| format!("{path}: no header line"))?
        .clone();
    let col = |name: &str| headers.iter().position(|h| h.trim() == name);
    let t_col = col("t_s").ok_or_else(|| anyhow!("{path}: needs a column `t_s`"))?;
    let (a_col, scale) = match (col("steer_rad"), col("steer_deg")) {
        (Some(c), _) => (c, 1.0),
        (None, Some(c)) => (c, 1f64.to_radians()),
        _ => bail!("{path}: needs a column `steer_rad` or `steer_deg`"),
    };
    let (mut time, mut angle) = (Vec::new(), Vec::new());
    for (k, record) in reader.records().enumerate() {
        let line = k + 2;
        let record = record.with_context(|| format!("{path}:{line}: malformed row"))?;
        let field = |c: usize, what: &str| csv_number(&record, c, path, line, what);
        let t = field(t_col, "t_s")?;
        if !(0.0..=1e4).contains(&t) {
            bail!(
                "{path}:{line}: t_s = {}: must lie within 0 … 10000 s",
                short(t)
            );
        }
        if let Some(&prev) = time.last() {
            // A step written as 1 µs may read back a hair shorter.
            if t < prev + MIN_TABLE_STEP * (1.0 - 1e-6) {
                bail!(
                    "{path}:{line}: t_s = {}: the times must increase by at least {MIN_TABLE_STEP} s (previous {})",
                    short(t),
                    short(prev)
                );
            }
        }
        if time.len() == MAX_TABLE_ROWS {
            bail!("{path}:{line}: a steer table has at most {MAX_TABLE_ROWS} rows");
        }
        time.push(t);
        let a = field(a_col, headers.get(a_col).unwrap_or(""))? * scale;
        if a.abs() > std::f64::consts::FRAC_PI_2 {
            bail!(
                "{path}:{line}: {} = {}: a road-wheel angle lies within ±90°",
                headers.get(a_col).unwrap_or(""),
                short(a / scale)
            );
        }
        angle.push(a);
    }
    if time.is_empty() {
        bail!("{path}: the steer table has no rows");
    }
    Ok(SteerInput::Table { time, angle })
}

/// A brake application `TARGET:LEVEL@START[/RAMP]`:
/// TARGET = `all` | `towing` | `trailer` (every towed unit) | a unit name, optionally with an
/// axle `.aK` (1 = front) and a side `-left` / `-right`; LEVEL = a deceleration `0.4g` or
/// `3m/s2` (load-proportional torque per hub), a torque per hub `8000Nm`, or `lock`;
/// START and RAMP are times (`2s`, `300ms`). Example: `semitrailer.a3-left:lock@1.5s`.
///
/// `what` names the argument in messages (`--brake`, or Python's `brake`).
pub fn brake(spec: &str, c: &Combination, what: &str) -> Result<BrakeApplication> {
    let fail = |why: String| anyhow!("{what} `{}`: {why}", clip(spec, 40));
    let (target, rest) = spec
        .split_once(':')
        .ok_or_else(|| fail("expected TARGET:LEVEL@START, e.g. all:0.4g@2s".into()))?;
    let (level, timing) = rest
        .split_once('@')
        .ok_or_else(|| fail("expected LEVEL@START after the target, e.g. 0.4g@2s".into()))?;
    let (target, side) = match target.rsplit_once('-') {
        Some((t, "left")) => (t, Some(Side::Left)),
        Some((t, "right")) => (t, Some(Side::Right)),
        _ => (target, None),
    };
    let (unit, axle) = match target.split_once(".a") {
        Some((u, k)) => {
            let k: usize = k
                .parse()
                .map_err(|_| fail(format!("axle `a{k}` must be a number, a1 = the front axle")))?;
            (u, Some(k))
        }
        None => (target, None),
    };
    let units = match unit {
        "all" => BrakeUnits::All,
        "towing" => BrakeUnits::Towing,
        "trailer" | "trailers" | "towed" => BrakeUnits::Towed,
        name => match c.unit_index(name) {
            Some(i) => BrakeUnits::Unit(i),
            None => {
                let names: Vec<&str> = c.units.iter().map(|u| u.name.as_str()).collect();
                return Err(fail(format!(
                    "no unit `{name}`; targets are all, towing, trailer or one of {}",
                    names.join(", ")
                )));
            }
        },
    };
    let axle = match (axle, units) {
        (None, _) => None,
        (Some(k), BrakeUnits::Unit(i)) => {
            let n = c.units.get(i).map_or(0, |u| u.axles.len());
            if k == 0 || k > n {
                return Err(fail(format!("unit `{unit}` has axles a1 … a{n}")));
            }
            Some(k - 1)
        }
        (Some(_), _) => return Err(fail("an axle `.aK` needs a unit name".into())),
    };
    let level = if level == "lock" {
        BrakeLevel::Lock
    } else {
        match number_unit(level)? {
            (x, "g") if (0.0..=2.0).contains(&x) => BrakeLevel::Deceleration(x * GRAVITY),
            (x, "m/s2") if (0.0..=20.0).contains(&x) => BrakeLevel::Deceleration(x),
            (x, "Nm") if (0.0..=1e6).contains(&x) => BrakeLevel::Torque(x),
            (x, "g" | "m/s2" | "Nm") if x > 0.0 => {
                return Err(fail(
                    "the level lies within 0 … 2 g (20 m/s2) or 0 … 1e6 Nm per hub".into(),
                ))
            }
            (_, "g" | "m/s2" | "Nm") => return Err(fail("the level must not be negative".into())),
            (_, u) => {
                return Err(fail(format!(
                    "level unit `{u}`: use g, m/s2, Nm or the word lock"
                )))
            }
        }
    };
    let (start, ramp) = match timing.split_once('/') {
        Some((s, r)) => (time(s)?, time(r)?),
        None => (time(timing)?, 0.0),
    };
    if start < 0.0 || ramp < 0.0 {
        return Err(fail("start and ramp must not be negative".into()));
    }
    Ok(BrakeApplication {
        units,
        axle,
        side,
        level,
        start,
        ramp,
    })
}

/// Field `c` of a CSV row as a finite number; errors name the file, line and column.
fn csv_number(
    record: &csv::StringRecord,
    c: usize,
    path: &str,
    line: usize,
    what: &str,
) -> Result<f64> {
    let v = record.get(c).unwrap_or("").trim();
    let x: f64 = v
        .parse()
        .with_context(|| format!("{path}:{line}: {what} = `{}` is not a number", clip(v, 40)))?;
    if !x.is_finite() {
        bail!("{path}:{line}: {what} = {} must be finite", clip(v, 40));
    }
    Ok(x)
}

/// A path from a CSV of waypoints with columns `x_m`, `y_m`.
pub fn waypoints(path: &str) -> Result<Path> {
    let text = crate::text::read(std::path::Path::new(path))
        .with_context(|| format!("cannot read path `{path}`"))?;
    waypoints_from(&text, path)
}

/// A path from the CSV `text` of waypoints of the file `path` (for messages).
pub fn waypoints_from(text: &str, path: &str) -> Result<Path> {
    let max = roadtrain::driver::MAX_WAYPOINTS;
    let points = pairs_from(text, path, ["x_m", "y_m"], (max, "a path", "waypoints"))?;
    Path::from_waypoints(&points).map_err(|e| anyhow!("{path}: {e}"))
}

/// The rows of two named numeric columns of the CSV `text` of the file `path`, at most
/// `max` rows (`what` has at most `max` `rows`); errors name the file, line and column.
fn pairs_from(
    text: &str,
    path: &str,
    names: [&str; 2],
    (max, what, rows): (usize, &str, &str),
) -> Result<Vec<(f64, f64)>> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .with_context(|| format!("{path}: no header line"))?
        .clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| anyhow!("{path}: needs columns `{}` and `{}`", names[0], names[1]))
    };
    let (ac, bc) = (col(names[0])?, col(names[1])?);
    let mut points = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k + 2;
        let record = record.with_context(|| format!("{path}:{line}: malformed row"))?;
        if points.len() == max {
            bail!("{path}:{line}: {what} has at most {max} {rows}");
        }
        points.push((
            csv_number(&record, ac, path, line, names[0])?,
            csv_number(&record, bc, path, line, names[1])?,
        ));
    }
    Ok(points)
}

/// A road slope (`--grade`, `--cross-slope`): a constant in percent (`6`, `6%`, `-3%`), or a
/// CSV profile against station with columns `station_m` and `slope_pct`; `what` names the
/// argument in messages.
pub fn slope(spec: &str, what: &str) -> Result<Profile> {
    let number = spec.trim().trim_end_matches('%');
    if let Ok(pct) = number.parse::<f64>() {
        return Profile::constant(pct / 100.0)
            .map_err(|e| anyhow!("{what} {}: {e}", clip(spec, 40)));
    }
    let text = crate::text::read(std::path::Path::new(spec)).with_context(|| {
        format!(
            "{what}: `{}` is neither a percentage nor a readable profile",
            clip(spec, 60)
        )
    })?;
    slope_table_from(&text, spec)
}

/// A slope profile from the CSV `text` of the file `path` (for messages).
pub fn slope_table_from(text: &str, path: &str) -> Result<Profile> {
    let what = (MAX_TABLE_ROWS, "a slope profile", "rows");
    let points = pairs_from(text, path, ["station_m", "slope_pct"], what)?;
    let points = points
        .into_iter()
        .map(|(s, pct)| (s, pct / 100.0))
        .collect();
    Profile::table(points).map_err(|e| anyhow!("{path}: {e}"))
}

/// A manoeuvre setting `KEY=VALUE` (a plain number in the key's unit).
pub fn key_value(spec: &str) -> Result<(String, f64)> {
    key_value_of("--set", "KEY=VALUE, e.g. speed_kmh=80", spec)
}

/// `NAME=VALUE` of `--input`, the messages naming it.
pub fn input_value(spec: &str) -> Result<(String, f64)> {
    key_value_of("--input", "NAME=VALUE, e.g. steer_rad=0.01", spec)
}

/// `KEY=VALUE` of flag `flag` (`--set`, `--input`), `form` the expected form in words.
fn key_value_of(flag: &str, form: &str, spec: &str) -> Result<(String, f64)> {
    let (k, v) = spec
        .split_once('=')
        .ok_or_else(|| anyhow!("{flag} `{}`: expected {form}", clip(spec, 40)))?;
    let x: f64 = v.trim().parse().map_err(|_| {
        anyhow!(
            "{flag} `{}`: `{}` is not a number (the unit is in the name)",
            clip(spec, 40),
            clip(v, 40)
        )
    })?;
    Ok((k.trim().to_string(), x))
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_with_units() {
        assert_eq!(
            steer("const:2deg").unwrap(),
            SteerInput::Constant {
                angle: 2f64.to_radians()
            }
        );
        assert_eq!(
            steer("single-sine:amp=1.5deg,freq=0.4Hz,start=1s").unwrap(),
            SteerInput::SingleSine {
                amplitude: 1.5f64.to_radians(),
                frequency: 0.4,
                start: 1.0
            }
        );
        assert_eq!(
            steer("sine:amp=0.01rad,freq=500ms")
                .unwrap_err()
                .to_string(),
            "`500ms`: a frequency needs the unit Hz (got `ms`)"
        );
        assert!(steer("const:2")
            .unwrap_err()
            .to_string()
            .contains("in steer spec `const:2`"));
        assert!(steer("sine:amp=2deg,frq=1Hz")
            .unwrap_err()
            .to_string()
            .contains("unknown parameter `frq`"));
        assert!(steer("wobble:1deg").is_err());
        assert_eq!(time("2e-1s").unwrap(), 0.2);
    }
}
