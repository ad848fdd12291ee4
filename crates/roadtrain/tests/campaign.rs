//! A campaign of bad inputs, as a hostile user would try them: seeded mutations of every
//! preset and of the shipped `.tir` file. Each mutated file is loaded; a refusal must name the
//! field (and line) it broke; an accepted vehicle drives 2 s of an 80 km/h lane change, which
//! must end with a reason and never put a non-finite number in its output. Nothing may panic
//! and nothing may hang (every run has a step budget). The counts go to docs/validation.md.

use std::panic::{catch_unwind, AssertUnwindSafe};

use rayon::prelude::*;
use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::trajectory::StopReason;
use roadtrain::vehicle::{from_toml, from_toml_with, presets, Combination, VehicleErrors};

/// Mutations per preset and of the tyre file.
const PER_PRESET: u64 = 250;
const OF_TYRE: u64 = 500;

/// SplitMix64: a small seeded generator, the same sequence on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Byte ranges of the numeric literals of `text` outside comments.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split(['#', '$', '!']).next().unwrap_or("");
        let b = code.as_bytes();
        let mut k = 0;
        while k < b.len() {
            let starts = (b[k].is_ascii_digit() || b[k] == b'-')
                && (k == 0 || matches!(b[k - 1], b' ' | b'=' | b'[' | b',' | b'\t'));
            if starts {
                let e = (k + 1..b.len())
                    .find(|&j| {
                        !(b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E' | b'+' | b'-'))
                    })
                    .unwrap_or(b.len());
                if code[k..e].parse::<f64>().is_ok() {
                    out.push((offset + k, offset + e));
                }
                k = e;
            } else {
                k += 1;
            }
        }
        offset += line.len();
    }
    out
}

/// One seeded mutation of `text`: a number replaced by a hostile value, a line deleted or
/// doubled, a key misspelt, or a few bytes flipped.
fn mutate(text: &str, rng: &mut Rng) -> (String, String) {
    let nums = numbers(text);
    let kind = rng.below(10);
    if kind < 7 && !nums.is_empty() {
        let (a, b) = nums[rng.below(nums.len())];
        let x: f64 = text[a..b].parse().unwrap_or(1.0);
        let replacements = [
            "0".to_string(),
            format!("{}", -x),
            format!("{:e}", x * 1e30),
            format!("{:e}", x * 1e-30),
            "nan".into(),
            "inf".into(),
            "-inf".into(),
            "1e300".into(),
            format!("{}", x * 10.0),
            format!("{}", x / 10.0),
            format!("{}", x * 1.5),
            format!("{}", (rng.next() % 2_000_001) as f64 / 1000.0 - 1000.0),
            "\"text\"".into(),
            String::new(),
        ];
        let r = &replacements[rng.below(replacements.len())];
        let what = format!("`{}` → `{r}`", &text[a..b]);
        (format!("{}{r}{}", &text[..a], &text[b..]), what)
    } else {
        let lines: Vec<&str> = text.lines().collect();
        let k = rng.below(lines.len().max(1));
        let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        let what = match kind {
            7 => {
                out.remove(k);
                format!("line {} deleted", k + 1)
            }
            8 => {
                out.insert(k, lines[k].to_string());
                format!("line {} doubled", k + 1)
            }
            _ => {
                let mut bytes = out[k].clone().into_bytes();
                if !bytes.is_empty() {
                    let j = rng.below(bytes.len());
                    let pool = b"_=[]{}\"'.x0\\ ";
                    bytes[j] = pool[rng.below(pool.len())];
                }
                out[k] = String::from_utf8_lossy(&bytes).into_owned();
                format!("line {} edited", k + 1)
            }
        };
        (out.join("\n"), what)
    }
}

#[derive(Default, Debug, Clone, Copy, PartialEq)]
struct Counts {
    tried: usize,
    refused: usize,
    accepted_with_warnings: usize,
    completed: usize,
    stopped: usize,
    diverged: usize,
    budget: usize,
    /// Refusals without a field path or line: must stay 0.
    unnamed: usize,
    /// Panics: must stay 0.
    panics: usize,
    /// Non-finite numbers in an output: must stay 0.
    non_finite: usize,
}

impl std::ops::Add for Counts {
    type Output = Counts;
    fn add(self, o: Counts) -> Counts {
        Counts {
            tried: self.tried + o.tried,
            refused: self.refused + o.refused,
            accepted_with_warnings: self.accepted_with_warnings + o.accepted_with_warnings,
            completed: self.completed + o.completed,
            stopped: self.stopped + o.stopped,
            diverged: self.diverged + o.diverged,
            budget: self.budget + o.budget,
            unnamed: self.unnamed + o.unnamed,
            panics: self.panics + o.panics,
            non_finite: self.non_finite + o.non_finite,
        }
    }
}

/// 2 s of an 80 km/h single-sine lane change (1.5°, 0.5 Hz) under a step budget of 20 000.
fn lane_change(c: &Combination) -> roadtrain::trajectory::Trajectory {
    let driven = c.units.iter().any(|u| u.axles.iter().any(|a| a.driven));
    let v = 80.0 / 3.6;
    let control = if driven {
        SpeedControl::Hold { target: v }
    } else {
        SpeedControl::FreeRolling
    };
    let steer = SteerInput::SingleSine {
        amplitude: 1.5f64.to_radians(),
        frequency: 0.5,
        start: 0.2,
    };
    let mut settings = Settings::new(2.0);
    settings.step_budget = 20_000;
    simulate(c, &Inputs::new(steer, control, v), &settings)
}

/// Loads `text` with `load` and drives the lane change, counting what happened.
fn trial(load: impl FnOnce() -> Result<Combination, VehicleErrors>, what: &str) -> Counts {
    let mut n = Counts {
        tried: 1,
        ..Counts::default()
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| match load() {
        Err(errors) => Err(errors),
        Ok(c) => Ok((c.warnings.is_empty(), lane_change(&c))),
    }));
    match outcome {
        Err(_) => {
            eprintln!("PANIC on {what}");
            n.panics = 1;
        }
        Ok(Err(errors)) => {
            n.refused = 1;
            if std::env::var_os("CAMPAIGN_VERBOSE").is_some() {
                eprintln!("refused {what}: {}", errors.0[0]);
            }
            if errors.0.is_empty()
                || errors
                    .0
                    .iter()
                    .any(|e| e.path.is_empty() && e.line.is_none())
            {
                eprintln!("unnamed refusal on {what}: {errors}");
                n.unnamed = 1;
            }
        }
        Ok(Ok((quiet, t))) => {
            n.accepted_with_warnings = usize::from(!quiet);
            if let Some((col, time)) = t.first_non_finite() {
                eprintln!("non-finite `{col}` at t = {time} on {what}");
                n.non_finite = 1;
            }
            match t.stop {
                StopReason::EndTime => n.completed = 1,
                StopReason::Diverged { ref reason } => {
                    eprintln!("diverged at t = {:.3} s on {what}: {reason}", t.stop_time);
                    n.diverged = 1;
                }
                StopReason::Budget { .. } => n.budget = 1,
                _ => n.stopped = 1,
            }
        }
    }
    n
}

fn shipped_tyre(name: &str) -> Result<String, String> {
    presets::tyre_file(name)
        .map(str::to_string)
        .ok_or_else(|| format!("no shipped tyre file `{name}`"))
}

#[test]
fn mutated_presets_and_tyre_files_never_panic_hang_or_give_nan() {
    let per_preset: Vec<(&str, Counts)> = presets::PRESETS
        .par_iter()
        .map(|p| {
            let counts = (0..PER_PRESET)
                .map(|k| {
                    let mut rng = Rng(0x5EED_0000 + k + 1000 * p.name.len() as u64);
                    let (text, what) = mutate(p.toml, &mut rng);
                    trial(
                        || from_toml(&text, "mutated.toml"),
                        &format!("{} ({what})", p.name),
                    )
                })
                .fold(Counts::default(), |a, b| a + b);
            (p.name, counts)
        })
        .collect();
    let tir = presets::tyre_file("335_65R22_5_G275MSA_95psi.tir").unwrap();
    let vehicle = presets::find("tractor-semitrailer").unwrap().toml;
    let tyre = (0..OF_TYRE)
        .into_par_iter()
        .map(|k| {
            let mut rng = Rng(0x7153_0000 + k);
            let (text, what) = mutate(tir, &mut rng);
            trial(
                || {
                    from_toml_with(vehicle, "ts.toml", &|name| {
                        if name == "335_65R22_5_G275MSA_95psi.tir" {
                            Ok(text.clone())
                        } else {
                            shipped_tyre(name)
                        }
                    })
                },
                &format!(".tir ({what})"),
            )
        })
        .reduce(Counts::default, |a, b| a + b);
    let mut total = Counts::default();
    for (name, c) in &per_preset {
        eprintln!("{name:<36} {c:?}");
        total = total + *c;
    }
    eprintln!("{:<36} {tyre:?}", "shipped .tir");
    eprintln!("{:<36} {total:?}", "all presets");
    for (what, c) in per_preset
        .iter()
        .map(|(n, c)| (*n, *c))
        .chain([("tyre", tyre)])
    {
        assert_eq!(c.panics, 0, "{what}: panics");
        assert_eq!(c.non_finite, 0, "{what}: non-finite output");
        assert_eq!(c.unnamed, 0, "{what}: a refusal that names no field");
        assert_eq!(
            c.tried,
            c.refused + c.completed + c.stopped + c.diverged + c.budget,
            "{what}"
        );
        // A hostile value is refused at loading, with its field, not met later as a
        // divergence that names none.
        assert_eq!(c.diverged + c.budget, 0, "{what}: {c:?}");
    }
    // The campaign exercises both sides: many refusals, many accepted runs.
    assert!(total.refused > 500 && total.completed > 500, "{total:?}");
    assert!(tyre.refused > 100 && tyre.completed > 100, "{tyre:?}");
}

/// A generated combination: a towing unit and up to three towed units on kingpins or
/// drawbars, each value drawn over a range wider than the plausible one (so that some files
/// are refused) — as TOML.
fn generated_vehicle(rng: &mut Rng) -> String {
    let mut u = |lo: f64, hi: f64| lo + (hi - lo) * (rng.next() >> 11) as f64 / (1u64 << 53) as f64;
    let n = 1 + (u(0.0, 4.0) as usize).min(3);
    let mut s = String::from("name = \"generated\"\n");
    for i in 0..n {
        let len = u(2.0, 16.0);
        // The towing unit: a steer axle and a rear group; a towed unit: one group.
        let axles = (1 + (u(0.0, 3.0) as usize).min(2)).max(if i == 0 { 2 } else { 1 });
        let first = u(0.15, 0.6) * len;
        let spacing = u(1.0, 1.5);
        let last = (first + spacing * (axles - 1) as f64).min(0.98 * len);
        // Between the supports, mostly: the kingpin (0.5 m) or the steer axle, and the rear
        // group, with some outside so that the static loads refuse a few.
        let front = if i == 0 { first } else { 0.5 };
        let cog = u(front - 0.3, last + 0.3).clamp(0.05 * len, 0.95 * len);
        let mass = libm::pow(10f64, u(2.5, 4.7));
        s.push_str(&format!(
            "[[units]]\nname = \"u{i}\"\nmass_kg = {mass}\nyaw_inertia_kg_m2 = {}\ncog_x_m = {cog}\ncog_height_m = {}\nbody = {{ length_m = {len}, width_m = {} }}\n",
            mass * (u(0.1, 0.45) * len).powi(2),
            u(0.3, 2.5),
            u(2.0, 2.6)
        ));
        if i > 0 {
            s.push_str("front_coupling = { kind = \"kingpin\", x_m = 0.5, height_m = 1.1 }\n");
        }
        if i + 1 < n {
            s.push_str(&format!(
                "rear_coupling = {{ kind = \"fifth_wheel\", x_m = {}, height_m = 1.1 }}\n",
                (last - u(0.0, 0.8)).max(0.1)
            ));
        }
        for k in 0..axles {
            let x = if axles == 1 {
                first
            } else {
                first + (last - first) * k as f64 / (axles - 1) as f64
            };
            s.push_str(&format!(
                "[[units.axles]]\nx_m = {x}\nhalf_track_m = {}\nroll_stiffness_n_m_per_rad = {}\n",
                u(0.5, 1.3),
                libm::pow(10f64, u(4.5, 6.5))
            ));
            if i == 0 && k == 0 {
                s.push_str("steering = \"driver\"\n");
            } else {
                s.push_str("group = \"g\"\n");
            }
            if i == 0 && k == axles - 1 {
                s.push_str("driven = true\n");
            }
            if u(0.0, 1.0) < 0.5 {
                s.push_str("tyre = { model = \"magic_formula\", file = \"335_65R22_5_G275MSA_95psi.tir\" }\n");
            } else {
                s.push_str(&format!(
                    "tyre = {{ model = \"brush\", cornering_stiffness_n_per_rad = {}, friction_coefficient = {} }}\n",
                    libm::pow(10f64, u(4.0, 6.0)),
                    u(0.1, 1.2)
                ));
            }
        }
    }
    s
}

#[test]
fn every_generated_vehicle_the_loader_accepts_drives_a_lane_change_without_nan() {
    let counts = (0..400u64)
        .into_par_iter()
        .map(|k| {
            let text = generated_vehicle(&mut Rng(0xC0FF_EE00 + k));
            trial(
                || from_toml(&text, "generated.toml"),
                &format!("generated vehicle {k}"),
            )
        })
        .reduce(Counts::default, |a, b| a + b);
    eprintln!("generated vehicles: {counts:?}");
    assert_eq!(counts.panics, 0);
    assert_eq!(counts.non_finite, 0);
    assert_eq!(counts.unnamed, 0);
    assert!(counts.completed > 100, "{counts:?}");
}
