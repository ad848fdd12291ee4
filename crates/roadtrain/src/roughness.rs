//! A rough road's two wheel tracks (`docs/model.md`, "Road roughness"): the elevation of the
//! left and right track against station, which the plane model sees as a road roll angle
//! under each axle, φ_r(s) = (z_L(s) − z_R(s))/B (B the tracks' spacing; positive with the
//! left track higher, so rolling the axle to the right as `roll.rs` counts roll).
//!
//! Two things follow from it (`sim/rhs.rs`): the road's normal under an axle tilts by φ_r,
//! so its load N pushes it sideways in the road plane by −N φ_r (downhill, as gravity does on
//! a cross-slope); and on the dynamic roll model the axle's tyres deflect by its roll less
//! φ_r. The mean elevation of the tracks (heave, pitch) is not modelled.
//!
//! [`TwoTrack::iso8608`] makes a profile of a stated ISO 8608 class: the displacement PSD
//! G_d(n) = G_d(n₀)(n/n₀)^−2, n₀ = 0.1 cycle/m, as a sum of cosines at n_i = i/L with random
//! phases (one ChaCha8 stream from the seed); the right track shares each cosine with the left
//! in the proportion γ(n) = exp(−4 n B) and takes the rest with a phase of its own, so both
//! tracks have the class's PSD and their coherence falls from 1 at long waves to e⁻¹ at a
//! wavelength of 4B (an assumption: ISO 8608 gives single tracks only).

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Spacing of the two wheel tracks a profile describes unless its file says otherwise \[m\].
pub const TRACK_SPACING: f64 = 1.8;

/// The ISO 8608 classes A–H: G_d(n₀) at n₀ = 0.1 cycle/m, the geometric mean of each class
/// \[m³\].
pub const ISO8608_CLASSES: [(char, f64); 8] = [
    ('A', 16e-6),
    ('B', 64e-6),
    ('C', 256e-6),
    ('D', 1024e-6),
    ('E', 4096e-6),
    ('F', 16384e-6),
    ('G', 65536e-6),
    ('H', 262144e-6),
];

/// Lowest spatial frequency of a generated profile \[cycle/m\] (ISO 8608's fitted range).
pub const LOWEST_FREQUENCY: f64 = 0.011;

/// A two-track elevation profile against station.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoTrack {
    station: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
    /// Spacing of the two tracks B \[m\].
    pub track_spacing: f64,
}

impl TwoTrack {
    /// A profile from stations (strictly increasing) \[m\] and the two tracks' elevations \[m\].
    pub fn new(
        station: Vec<f64>,
        left: Vec<f64>,
        right: Vec<f64>,
        track_spacing: f64,
    ) -> Result<Self, String> {
        if station.len() < 2 || left.len() != station.len() || right.len() != station.len() {
            return Err("a profile needs at least two stations, each with both tracks".into());
        }
        if !(track_spacing.is_finite() && (0.5..=4.0).contains(&track_spacing)) {
            return Err(format!(
                "track_spacing_m = {track_spacing}: must lie within 0.5 … 4 m"
            ));
        }
        for i in 0..station.len() {
            let row = i + 1;
            if !station[i].is_finite() || !left[i].is_finite() || !right[i].is_finite() {
                return Err(format!("point {row}: not a finite number"));
            }
            if left[i].abs() > 1.0 || right[i].abs() > 1.0 {
                return Err(format!(
                    "point {row}: an elevation beyond ±1 m is not road roughness"
                ));
            }
            if i > 0 && station[i] <= station[i - 1] {
                return Err(format!(
                    "point {row}: station {} m does not increase",
                    station[i]
                ));
            }
        }
        Ok(TwoTrack {
            station,
            left,
            right,
            track_spacing,
        })
    }

    /// Reads a profile from CSV text: a header naming `station_m`, `left_m` and `right_m`
    /// (any order, other columns ignored), one row per station; `#` lines are comments, and
    /// `# track_spacing_m = B` gives the tracks' spacing (else [`TRACK_SPACING`]). Errors name
    /// `file`, the line and the rule broken.
    pub fn from_csv(text: &str, file: &str) -> Result<Self, String> {
        let mut spacing = TRACK_SPACING;
        let mut columns: Option<[usize; 3]> = None;
        let (mut station, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
        for (n, line) in text.lines().enumerate() {
            let at = |m: String| format!("{file}: line {}: {m}", n + 1);
            let line = line.trim();
            if let Some(comment) = line.strip_prefix('#') {
                if let Some((key, value)) = comment.split_once('=') {
                    if key.trim() == "track_spacing_m" {
                        spacing = value.trim().parse().map_err(|_| {
                            at(format!("track_spacing_m = {}: not a number", value.trim()))
                        })?;
                    }
                }
                continue;
            }
            if line.is_empty() {
                continue;
            }
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            let Some(cols) = columns else {
                let find = |name: &str| {
                    cells
                        .iter()
                        .position(|c| *c == name)
                        .ok_or_else(|| at(format!("the header has no `{name}` column")))
                };
                columns = Some([find("station_m")?, find("left_m")?, find("right_m")?]);
                continue;
            };
            let mut value = [0.0; 3];
            for (v, &c) in value.iter_mut().zip(&cols) {
                let cell = cells
                    .get(c)
                    .ok_or_else(|| at(format!("{} cells, the header has more", cells.len())))?;
                *v = cell
                    .parse()
                    .map_err(|_| at(format!("`{cell}` is not a number")))?;
            }
            station.push(value[0]);
            left.push(value[1]);
            right.push(value[2]);
        }
        if columns.is_none() {
            return Err(format!("{file}: no header (station_m, left_m, right_m)"));
        }
        TwoTrack::new(station, left, right, spacing).map_err(|e| format!("{file}: {e}"))
    }

    /// The profile as CSV (the format [`TwoTrack::from_csv`] reads), elevations to 0.1 mm.
    pub fn to_csv(&self, comments: &[String]) -> String {
        let mut out = String::new();
        for c in comments {
            out.push_str(&format!("# {c}\n"));
        }
        out.push_str(&format!("# track_spacing_m = {}\n", self.track_spacing));
        out.push_str("station_m,left_m,right_m\n");
        for i in 0..self.station.len() {
            out.push_str(&format!(
                "{},{:.4},{:.4}\n",
                self.station[i], self.left[i], self.right[i]
            ));
        }
        out
    }

    /// A profile of ISO 8608 class `class` (A–H) from `seed`, over `length` \[m\] from
    /// station 0 at `spacing` \[m\] (module docs). Waves shorter than four spacings are left
    /// out.
    pub fn iso8608(class: char, seed: u64, length: f64, spacing: f64) -> Result<Self, String> {
        let g0 = ISO8608_CLASSES
            .iter()
            .find(|(c, _)| *c == class.to_ascii_uppercase())
            .ok_or_else(|| format!("class `{class}`: ISO 8608 classes are A … H"))?
            .1;
        if !(length.is_finite() && (10.0..=1.0e5).contains(&length)) {
            return Err(format!("length {length} m: must lie within 10 m … 100 km"));
        }
        if !(spacing.is_finite() && (0.01..=1.0).contains(&spacing)) {
            return Err(format!("spacing {spacing} m: must lie within 0.01 … 1 m"));
        }
        let b = TRACK_SPACING;
        let n_points = (length / spacing).round() as usize + 1;
        let dn = 1.0 / length;
        let highest = 0.25 / spacing;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut phase = || {
            let u = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
            2.0 * std::f64::consts::PI * u
        };
        let (mut left, mut right) = (vec![0.0; n_points], vec![0.0; n_points]);
        let mut i = (LOWEST_FREQUENCY / dn).ceil() as usize;
        loop {
            let n = i as f64 * dn;
            if n > highest {
                break;
            }
            let amplitude = (2.0 * g0 * (n / 0.1).powi(-2) * dn).sqrt();
            let gamma = libm::exp(-4.0 * n * b);
            let (own, shared) = (phase(), phase());
            let (a_shared, a_own) = (amplitude * gamma, amplitude * (1.0 - gamma * gamma).sqrt());
            // Each cosine along the stations by rotation: e^{i(θ + 2π n s_j)}.
            let step = 2.0 * std::f64::consts::PI * n * spacing;
            let (rs, rc) = libm::sincos(step);
            let (mut sl, mut cl) = libm::sincos(shared);
            let (mut so, mut co) = libm::sincos(own);
            for j in 0..n_points {
                left[j] += amplitude * cl;
                right[j] += a_shared * cl + a_own * co;
                (cl, sl) = (cl * rc - sl * rs, sl * rc + cl * rs);
                (co, so) = (co * rc - so * rs, so * rc + co * rs);
            }
            i += 1;
        }
        let station = (0..n_points).map(|j| j as f64 * spacing).collect();
        TwoTrack::new(station, left, right, b)
    }

    /// First and last station \[m\].
    pub fn extent(&self) -> (f64, f64) {
        (self.station[0], *self.station.last().expect("two points"))
    }

    /// The road roll angle φ_r \[rad\] and its rate along the road dφ_r/ds \[rad/m\] at
    /// station `s`: a cubic Hermite curve through the stations' values with central-difference
    /// slopes (Catmull–Rom), so that the rate is continuous and an adaptive step is not cut
    /// at every station; level beyond the ends.
    pub fn roll_at(&self, s: f64) -> (f64, f64) {
        let (first, last) = self.extent();
        if !(s > first && s < last) {
            return (0.0, 0.0);
        }
        let n = self.station.len();
        let j = self.station.partition_point(|&x| x <= s) - 1;
        let d = |i: usize| (self.left[i] - self.right[i]) / self.track_spacing;
        let slope = |i: usize| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (d(b) - d(a)) / (self.station[b] - self.station[a])
        };
        let h = self.station[j + 1] - self.station[j];
        let t = (s - self.station[j]) / h;
        let (p0, p1, m0, m1) = (d(j), d(j + 1), slope(j) * h, slope(j + 1) * h);
        let (t2, t3) = (t * t, t * t * t);
        let value = (2.0 * t3 - 3.0 * t2 + 1.0) * p0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * p1
            + (t3 - t2) * m1;
        let rate = ((6.0 * t2 - 6.0 * t) * p0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * p1
            + (3.0 * t2 - 2.0 * t) * m1)
            / h;
        (value, rate)
    }

    /// Root-mean-square road roll angle over the profile \[rad\].
    pub fn roll_rms(&self) -> f64 {
        let b = self.track_spacing;
        let sum: f64 = self
            .left
            .iter()
            .zip(&self.right)
            .map(|(l, r)| ((l - r) / b).powi(2))
            .sum();
        (sum / self.left.len() as f64).sqrt()
    }

    /// Root-mean-square elevation of the left and of the right track \[m\].
    pub fn elevation_rms(&self) -> (f64, f64) {
        let rms = |z: &[f64]| (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
        (rms(&self.left), rms(&self.right))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A generated track's variance is the class's PSD integrated over the band it spans,
    /// G_d(n₀) n₀² (1/n_lo − 1/n_hi), within the sampling error of one realisation.
    #[test]
    fn a_generated_track_has_its_class_variance() {
        let p = TwoTrack::iso8608('C', 1, 2000.0, 0.5).unwrap();
        let (l, r) = p.elevation_rms();
        let expected = (256e-6 * 0.01 * (1.0 / LOWEST_FREQUENCY - 1.0 / 0.5)).sqrt();
        assert!((l / expected - 1.0).abs() < 0.25, "{l} vs {expected}");
        assert!((r / expected - 1.0).abs() < 0.25, "{r} vs {expected}");
        // The same seed gives the same profile; another seed another one.
        assert_eq!(p, TwoTrack::iso8608('C', 1, 2000.0, 0.5).unwrap());
        assert_ne!(p, TwoTrack::iso8608('C', 2, 2000.0, 0.5).unwrap());
    }

    #[test]
    fn roll_interpolates_and_is_level_beyond_the_ends() {
        // A straight ramp of road roll: the Hermite curve through it is the ramp.
        let p = TwoTrack::new(
            vec![0.0, 10.0, 20.0],
            vec![0.0, 0.018, 0.036],
            vec![0.0, 0.0, 0.0],
            1.8,
        )
        .unwrap();
        let (phi, rate) = p.roll_at(5.0);
        assert!((phi - 0.005).abs() < 1e-15 && (rate - 0.001).abs() < 1e-15);
        // The rate is continuous across a station, the value passes through it.
        let (a, b) = (p.roll_at(10.0 - 1e-9), p.roll_at(10.0 + 1e-9));
        assert!((a.0 - 0.01).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9);
        assert_eq!(p.roll_at(-1.0), (0.0, 0.0));
        assert_eq!(p.roll_at(21.0), (0.0, 0.0));
    }

    #[test]
    fn csv_round_trips_and_bad_files_are_named() {
        let p = TwoTrack::iso8608('B', 3, 50.0, 0.5).unwrap();
        let text = p.to_csv(&["test".into()]);
        let q = TwoTrack::from_csv(&text, "p.csv").unwrap();
        assert_eq!(q.extent(), p.extent());
        assert!((q.roll_at(20.2).0 - p.roll_at(20.2).0).abs() < 1e-4);
        let e = TwoTrack::from_csv("station_m,left_m\n0,0\n", "bad.csv").unwrap_err();
        assert!(e.contains("bad.csv") && e.contains("right_m"), "{e}");
        let e =
            TwoTrack::from_csv("station_m,left_m,right_m\n0,0,0\n0,0,x\n", "bad.csv").unwrap_err();
        assert!(e.contains("line 3") && e.contains("`x`"), "{e}");
        let e =
            TwoTrack::from_csv("station_m,left_m,right_m\n1,0,0\n0,0,0\n", "bad.csv").unwrap_err();
        assert!(
            e.contains("point 2") && e.contains("does not increase"),
            "{e}"
        );
        assert!(TwoTrack::iso8608('Z', 1, 100.0, 0.5).is_err());
    }
}
