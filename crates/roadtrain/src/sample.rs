//! Sampled designs (Monte Carlo studies): vehicle-file keys drawn from uniform or normal
//! distributions, by plain random sampling or by Latin-hypercube sampling, reproducible from a
//! seed. A design is a list of sweep [`Case`]s, run and tabulated as a grid's are.
//!
//! The draws depend only on the seed, the number of cases and the order of the keys:
//! - one ChaCha8 stream, seeded with [`rand_chacha::rand_core::SeedableRng::seed_from_u64`];
//! - a uniform number in (0, 1) is `(k + ½) / 2⁵³` for the top 53 bits `k` of the next
//!   64-bit word (never 0 or 1, so a normal's quantile is always finite);
//! - random design: case by case, key by key, one uniform each;
//! - Latin hypercube (McKay, Beckman & Conover 1979): for each key in turn, a random
//!   permutation π of the n strata (Fisher–Yates from the last place down, swap index
//!   ⌊u·(i+1)⌋), then per case i the uniform (π(i) + u) / n — each key's n values fall one in
//!   each of n equally likely strata;
//! - a uniform is mapped to the distribution by its quantile function: `low + u·(high − low)`,
//!   or `mean + sd·Φ⁻¹(u)`.

// Input-driven code: no indexing that can panic on any input (fuzzed: fuzz/).
#![deny(clippy::indexing_slicing)]

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{ContinuousCDF, Normal};

use crate::number::clip;
use crate::sweep::{Case, SweepError, Vary, MAX_CASES};

/// How one key is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Uniform on [low, high].
    Uniform {
        /// Lower end, in the key's unit.
        low: f64,
        /// Upper end, in the key's unit.
        high: f64,
    },
    /// Normal with a mean and a standard deviation (untruncated: a design whose extreme draw
    /// the vehicle file rejects, e.g. a negative stiffness, is refused before any case runs,
    /// [`crate::sweep::check_extremes`]).
    Normal {
        /// Mean, in the key's unit.
        mean: f64,
        /// Standard deviation, in the key's unit (> 0).
        sd: f64,
    },
}

impl Distribution {
    /// The value at probability `u` ∈ (0, 1) (the quantile function).
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Distribution::Uniform { low, high } => low + u * (high - low),
            Distribution::Normal { mean, sd } => {
                // A validated sd > 0 always builds; the fallback keeps this total. The stream's
                // extreme uniforms (2⁻⁵⁴ from 0 or 1) are 8.3 standard deviations out; the
                // clamp holds there, where the inverse CDF's own arithmetic gives out.
                Normal::new(0.0, 1.0).map_or(f64::NAN, |n| {
                    mean + sd * n.inverse_cdf(u).clamp(-Z_MAX, Z_MAX)
                })
            }
        }
    }
}

/// One drawn key.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Vehicle-file key ([`crate::vehicle::edit`]), as a sweep's.
    pub key: String,
    /// Its distribution.
    pub distribution: Distribution,
}

impl Draw {
    /// Parses `KEY=uniform:LOW:HIGH` or `KEY=normal:MEAN:SD`.
    pub fn parse(spec: &str) -> Result<Draw, SweepError> {
        let bad = |message: &str| SweepError::Spec {
            spec: clip(spec, 60),
            message: message.to_string(),
        };
        let (key, dist) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=uniform:LOW:HIGH or KEY=normal:MEAN:SD"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("the key is empty"));
        }
        let parts: Vec<&str> = dist.split(':').map(str::trim).collect();
        let number = |s: &str| -> Result<f64, SweepError> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("`{}` is not a number", clip(s, 60))))
        };
        let distribution = match parts.as_slice() {
            ["uniform", a, b] => Distribution::Uniform {
                low: number(a)?,
                high: number(b)?,
            },
            ["normal", a, b] => Distribution::Normal {
                mean: number(a)?,
                sd: number(b)?,
            },
            _ => {
                return Err(bad(
                    "a sampled key is KEY=uniform:LOW:HIGH or KEY=normal:MEAN:SD",
                ))
            }
        };
        let draw = Draw {
            key: key.to_string(),
            distribution,
        };
        draw.check().map_err(|m| bad(&m))?;
        Ok(draw)
    }

    /// Checks the distribution's parameters: LOW < HIGH, SD > 0, all finite.
    pub fn check(&self) -> Result<(), String> {
        match self.distribution {
            Distribution::Uniform { low, high } if !(low.is_finite() && high.is_finite()) => {
                Err("uniform: LOW and HIGH must be numbers".into())
            }
            Distribution::Uniform { low, high } if low >= high => {
                Err(format!("uniform: LOW = {low} must be below HIGH = {high}"))
            }
            Distribution::Normal { mean, sd } if !(mean.is_finite() && sd.is_finite()) => {
                Err("normal: MEAN and SD must be numbers".into())
            }
            Distribution::Normal { sd, .. } if sd <= 0.0 => {
                Err(format!("normal: SD = {sd} must be positive"))
            }
            // Every draw must be a finite number: the extreme quantiles the stream can give
            // (u from 2⁻⁵⁴ to 1 − 2⁻⁵⁴, 8.3 standard deviations) must not overflow.
            d if ![U_MIN, U_MAX].iter().all(|&u| d.quantile(u).is_finite()) => Err(format!(
                "{}: its draws overflow (the extreme quantiles are not finite numbers)",
                match d {
                    Distribution::Uniform { .. } => "uniform",
                    Distribution::Normal { .. } => "normal",
                }
            )),
            _ => Ok(()),
        }
    }
}

/// How the cases are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Design {
    /// Independent draws.
    Random,
    /// Latin-hypercube: each key stratified into n equally likely intervals, one draw in each.
    #[default]
    LatinHypercube,
}

impl Design {
    /// Parses `random` or `lhs` (also `latin-hypercube`).
    pub fn parse(s: &str) -> Option<Design> {
        match s {
            "random" => Some(Design::Random),
            "lhs" | "latin-hypercube" => Some(Design::LatinHypercube),
            _ => None,
        }
    }

    /// The design's name as [`Design::parse`] reads it.
    pub fn name(&self) -> &'static str {
        match self {
            Design::Random => "random",
            Design::LatinHypercube => "lhs",
        }
    }
}

/// The standard normal quantile of [`U_MIN`] in magnitude, rounded up: Φ⁻¹(2⁻⁵⁴) = −8.29.
const Z_MAX: f64 = 8.3;
/// The smallest uniform number the stream gives, (0 + ½)/2⁵³.
const U_MIN: f64 = 0.5 / (1u64 << 53) as f64;
/// The largest, (2⁵³ − ½)/2⁵³.
const U_MAX: f64 = 1.0 - U_MIN;

/// The next uniform number in (0, 1) of the stream.
fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// `n` cases of `draws` by `design` from `seed`, numbered 0 … n − 1.
pub fn sample(
    draws: &[Draw],
    n: usize,
    seed: u64,
    design: Design,
) -> Result<Vec<Case>, SweepError> {
    let bad = |message: String| SweepError::Count { n, message };
    if n == 0 || n > MAX_CASES {
        return Err(bad(format!(
            "the number of cases must lie within 1 … {MAX_CASES}"
        )));
    }
    if draws.is_empty() {
        return Err(bad(
            "no key to draw: give KEY=uniform:LOW:HIGH or KEY=normal:MEAN:SD".into(),
        ));
    }
    for d in draws {
        d.check().map_err(|message| {
            SweepError::Key(crate::vehicle::edit::KeyError {
                key: d.key.clone(),
                message,
                suggestions: Vec::new(),
            })
        })?;
    }
    crate::sweep::refuse_repeated(draws.iter().map(|d| d.key.as_str()))?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // u[k][i]: the uniform of key k in case i.
    let u: Vec<Vec<f64>> = match design {
        Design::Random => {
            let mut u = vec![vec![0.0; n]; draws.len()];
            for i in 0..n {
                for column in u.iter_mut() {
                    if let Some(x) = column.get_mut(i) {
                        *x = uniform(&mut rng);
                    }
                }
            }
            u
        }
        Design::LatinHypercube => draws
            .iter()
            .map(|_| {
                let mut strata: Vec<usize> = (0..n).collect();
                for i in (1..n).rev() {
                    let j = ((uniform(&mut rng) * (i + 1) as f64) as usize).min(i);
                    strata.swap(i, j);
                }
                strata
                    .iter()
                    .map(|&s| (s as f64 + uniform(&mut rng)) / n as f64)
                    .collect()
            })
            .collect(),
    };
    Ok((0..n)
        .map(|i| Case {
            index: i,
            values: draws
                .iter()
                .zip(&u)
                .map(|(d, column)| {
                    d.distribution
                        .quantile(column.get(i).copied().unwrap_or(0.5))
                })
                .collect(),
        })
        .collect())
}

/// The keys of a design as a sweep's [`Vary`] list, each with its drawn values in case order
/// (what [`crate::sweep::check_keys`] and the sweep table read).
pub fn as_vary(draws: &[Draw], cases: &[Case]) -> Vec<Vary> {
    draws
        .iter()
        .enumerate()
        .map(|(k, d)| Vary {
            key: d.key.clone(),
            values: cases
                .iter()
                .map(|c| c.values.get(k).copied().unwrap_or(f64::NAN))
                .collect(),
        })
        .collect()
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn draws() -> Vec<Draw> {
        vec![
            Draw::parse("units.semitrailer.cog_z_m=uniform:1.6:2.4").unwrap(),
            Draw::parse("tyre.cornering_stiffness_n_rad=normal:300000:30000").unwrap(),
        ]
    }

    fn column(cases: &[Case], k: usize) -> Vec<f64> {
        cases.iter().map(|c| c.values[k]).collect()
    }

    #[test]
    fn draws_that_overflow_and_a_key_given_twice_are_refused() {
        for spec in [
            "k=uniform:-1e308:1e308",
            "k=normal:1e308:1e308",
            "k=normal:0:1e308",
        ] {
            let e = Draw::parse(spec).unwrap_err().to_string();
            assert!(e.contains("overflow"), "{spec}: {e}");
        }
        // The largest that does not overflow still draws finite numbers only.
        let wide = Draw::parse("k=uniform:-8e307:8e307").unwrap();
        let cases = sample(&[wide], 1000, 1, Design::Random).unwrap();
        assert!(cases.iter().all(|c| c.values[0].is_finite()));
        let twice = [draws()[0].clone(), draws()[0].clone()];
        let e = sample(&twice, 10, 1, Design::LatinHypercube)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("units.semitrailer.cog_z_m") && e.contains("twice"),
            "{e}"
        );
    }

    #[test]
    fn the_same_seed_gives_the_same_design_and_another_seed_another() {
        for design in [Design::Random, Design::LatinHypercube] {
            let a = sample(&draws(), 50, 7, design).unwrap();
            let b = sample(&draws(), 50, 7, design).unwrap();
            let c = sample(&draws(), 50, 8, design).unwrap();
            assert_eq!(a, b);
            assert_ne!(a, c);
            assert!(a.iter().enumerate().all(|(i, c)| c.index == i));
        }
    }

    #[test]
    fn a_latin_hypercube_puts_one_draw_in_each_stratum_of_each_key() {
        let n = 200;
        let cases = sample(&draws(), n, 3, Design::LatinHypercube).unwrap();
        // Key 0 is uniform on [1.6, 2.4]: stratum ⌊n (x − 1.6) / 0.8⌋.
        let mut seen = vec![0; n];
        for x in column(&cases, 0) {
            seen[((x - 1.6) / 0.8 * n as f64) as usize] += 1;
        }
        assert!(seen.iter().all(|&s| s == 1), "{seen:?}");
        // Key 1 is normal: the stratum of Φ((x − μ)/σ).
        let std = Normal::new(0.0, 1.0).unwrap();
        let mut seen = vec![0; n];
        for x in column(&cases, 1) {
            seen[(std.cdf((x - 3e5) / 3e4) * n as f64) as usize] += 1;
        }
        assert!(seen.iter().all(|&s| s == 1), "{seen:?}");
    }

    #[test]
    fn draws_have_their_distributions_moments() {
        // 4 000 independent draws: the sample mean and sd lie within 4 of their standard
        // errors of the distribution's: σ/√n for the mean; σ·√((κ − 1)/(4n)) for the sd, with
        // kurtosis κ = 1.8 for a uniform and 3 for a normal (σ/√(2n)).
        let n = 4000;
        let cases = sample(&draws(), n, 11, Design::Random).unwrap();
        let stats = |x: &[f64]| {
            let m = x.iter().sum::<f64>() / x.len() as f64;
            let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64;
            (m, v.sqrt())
        };
        let (m, s) = stats(&column(&cases, 0));
        let sd_u = 0.8 / 12f64.sqrt();
        assert!(
            (m - 2.0).abs() < 4.0 * sd_u / (n as f64).sqrt(),
            "uniform mean {m}"
        );
        assert!(
            (s - sd_u).abs() < 4.0 * sd_u * (0.8 / (4.0 * n as f64)).sqrt(),
            "uniform sd {s}"
        );
        assert!(column(&cases, 0).iter().all(|x| (1.6..=2.4).contains(x)));
        let (m, s) = stats(&column(&cases, 1));
        assert!(
            (m - 3e5).abs() < 4.0 * 3e4 / (n as f64).sqrt(),
            "normal mean {m}"
        );
        assert!(
            (s - 3e4).abs() < 4.0 * 3e4 / (2.0 * n as f64).sqrt(),
            "normal sd {s}"
        );
    }

    #[test]
    fn bad_specs_and_counts_are_refused_with_the_rule() {
        for (spec, rule) in [
            ("k=uniform:2:1", "must be below HIGH"),
            ("k=normal:1:0", "must be positive"),
            ("k=normal:1", "KEY=uniform:LOW:HIGH or KEY=normal:MEAN:SD"),
            ("k=beta:1:2", "KEY=uniform:LOW:HIGH or KEY=normal:MEAN:SD"),
            ("k=uniform:a:2", "`a` is not a number"),
            ("=uniform:1:2", "the key is empty"),
        ] {
            let e = Draw::parse(spec).unwrap_err().to_string();
            assert!(e.contains(rule), "{spec}: {e}");
        }
        assert!(sample(&draws(), 0, 1, Design::Random).is_err());
        assert!(sample(&[], 5, 1, Design::Random).is_err());
    }
}
