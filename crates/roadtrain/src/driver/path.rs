//! Paths for the driver to follow: straight, arc and clothoid segments joined tangentially,
//! or a polyline of waypoints, parameterised by arc length s with heading and curvature
//! (world frame, heading counter-clockwise from +X, curvature positive turning left).
//!
//! Straights and arcs are evaluated exactly; clothoids, waypoint polylines and parametric
//! curves are tabulated at a fine uniform arc-length step (positions integrated from the
//! heading with Simpson's rule) and interpolated. Beyond either end a path continues as the
//! straight line of its end tangent, so a driver can run on past it.

use crate::number::short;

/// A point of a path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathPoint {
    /// World X \[m\].
    pub x: f64,
    /// World Y \[m\].
    pub y: f64,
    /// Heading \[rad\].
    pub heading: f64,
    /// Curvature \[1/m\], positive to the left.
    pub curvature: f64,
}

/// One piece of a path, starting at arc length `s0` of the whole path.
#[derive(Debug, Clone, PartialEq)]
enum Piece {
    /// Straight line (curvature 0) or circular arc (constant curvature) from `start`.
    Arc { start: PathPoint, length: f64 },
    /// Tabulated at step `ds`: points at s = 0, ds, 2 ds, …
    Table { ds: f64, points: Vec<PathPoint> },
}

impl Piece {
    fn length(&self) -> f64 {
        match self {
            Piece::Arc { length, .. } => *length,
            Piece::Table { ds, points } => ds * (points.len() - 1) as f64,
        }
    }

    fn at(&self, s: f64) -> PathPoint {
        match self {
            Piece::Arc { start, .. } => along(start, s),
            Piece::Table { ds, points } => {
                let n = points.len() - 1;
                let k = ((s / ds).floor().max(0.0) as usize).min(n - 1);
                let f = s - k as f64 * ds;
                let (a, b) = (&points[k], &points[k + 1]);
                let curvature = a.curvature + (b.curvature - a.curvature) * f / ds;
                // Heading by the trapezoid of the curvature from the sample, position by
                // the midpoint heading: second order between samples.
                let heading = a.heading + f * (a.curvature + 0.5 * (curvature - a.curvature));
                let mid = 0.5 * (a.heading + heading);
                PathPoint {
                    x: a.x + f * libm::cos(mid),
                    y: a.y + f * libm::sin(mid),
                    heading,
                    curvature,
                }
            }
        }
    }
}

/// The point `s` along a constant-curvature piece from `p` (s may be negative).
fn along(p: &PathPoint, s: f64) -> PathPoint {
    let k = p.curvature;
    let heading = p.heading + k * s;
    let (x, y) = if k.abs() * s.abs() < 1e-9 {
        (
            p.x + s * libm::cos(p.heading),
            p.y + s * libm::sin(p.heading),
        )
    } else {
        (
            p.x + (libm::sin(heading) - libm::sin(p.heading)) / k,
            p.y - (libm::cos(heading) - libm::cos(p.heading)) / k,
        )
    };
    PathPoint {
        x,
        y,
        heading,
        curvature: k,
    }
}

/// A path.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    pieces: Vec<(f64, Piece)>,
    length: f64,
}

/// Waypoints a path may have.
pub const MAX_WAYPOINTS: usize = 100_000;
/// How far a waypoint may lie from the path's origin \[m\].
pub const MAX_COORDINATE: f64 = 1.0e5;
/// The longest path \[m\].
pub const MAX_LENGTH: f64 = 2.0e5;

/// Why a path cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PathError(pub String);

/// Builds a path piece by piece from a start pose.
#[derive(Debug, Clone)]
pub struct PathBuilder {
    end: PathPoint,
    pieces: Vec<(f64, Piece)>,
    length: f64,
}

/// Arc-length step of tabulated pieces \[m\].
const TABLE_STEP: f64 = 0.05;

impl PathBuilder {
    fn push(&mut self, piece: Piece) -> &mut Self {
        let l = piece.length();
        self.end = piece.at(l);
        self.pieces.push((self.length, piece));
        self.length += l;
        self
    }

    /// A straight of `length` \[m\].
    pub fn straight(&mut self, length: f64) -> &mut Self {
        let start = PathPoint {
            curvature: 0.0,
            ..self.end
        };
        self.push(Piece::Arc { start, length })
    }

    /// An arc of `radius` \[m\] turning through `angle` \[rad\] (positive: left).
    pub fn arc(&mut self, radius: f64, angle: f64) -> &mut Self {
        let start = PathPoint {
            curvature: angle.signum() / radius,
            ..self.end
        };
        self.push(Piece::Arc {
            start,
            length: radius * angle.abs(),
        })
    }

    /// A clothoid of `length` \[m\] whose curvature goes linearly from the current end's to
    /// `curvature` \[1/m\].
    pub fn clothoid(&mut self, length: f64, curvature: f64) -> &mut Self {
        let k0 = self.end.curvature;
        self.curve(length, |s| k0 + (curvature - k0) * s / length)
    }

    /// A piece of `length` \[m\] with curvature κ(s) \[1/m\], tabulated.
    pub fn curve(&mut self, length: f64, kappa: impl Fn(f64) -> f64) -> &mut Self {
        let n = ((length / TABLE_STEP).ceil() as usize).max(1);
        let ds = length / n as f64;
        let mut points = Vec::with_capacity(n + 1);
        let mut p = PathPoint {
            curvature: kappa(0.0),
            ..self.end
        };
        points.push(p);
        for k in 0..n {
            let (s0, s1) = (k as f64 * ds, (k + 1) as f64 * ds);
            let (k0, km, k1) = (kappa(s0), kappa(0.5 * (s0 + s1)), kappa(s1));
            // Heading by Simpson on κ; position by Simpson on (cos, sin) of the heading.
            let hm = p.heading + ds * (5.0 * k0 + 8.0 * km - k1) / 24.0;
            let h1 = p.heading + ds * (k0 + 4.0 * km + k1) / 6.0;
            let x = p.x + ds * (libm::cos(p.heading) + 4.0 * libm::cos(hm) + libm::cos(h1)) / 6.0;
            let y = p.y + ds * (libm::sin(p.heading) + 4.0 * libm::sin(hm) + libm::sin(h1)) / 6.0;
            p = PathPoint {
                x,
                y,
                heading: h1,
                curvature: k1,
            };
            points.push(p);
        }
        self.push(Piece::Table { ds, points })
    }

    /// The current end of the path.
    pub fn end(&self) -> PathPoint {
        self.end
    }

    /// The finished path.
    pub fn build(&self) -> Path {
        Path {
            pieces: self.pieces.clone(),
            length: self.length,
        }
    }
}

impl Path {
    /// Starts a path at (x, y) with `heading` \[rad\].
    pub fn builder(x: f64, y: f64, heading: f64) -> PathBuilder {
        PathBuilder {
            end: PathPoint {
                x,
                y,
                heading,
                curvature: 0.0,
            },
            pieces: Vec::new(),
            length: 0.0,
        }
    }

    /// A path through waypoints (x, y) \[m\]: the polyline's arc length, with heading and
    /// curvature from the circle through each point and its neighbours, tabulated.
    pub fn from_waypoints(points: &[(f64, f64)]) -> Result<Path, PathError> {
        Path::from_waypoints_checked(points)?;
        // Heading of each chord; curvature at each interior point: turn of the chords over
        // the mean chord length.
        let chord: Vec<(f64, f64)> = points
            .windows(2)
            .map(|w| {
                let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
                (libm::atan2(dy, dx), libm::hypot(dx, dy))
            })
            .collect();
        let mut s = vec![0.0];
        for c in &chord {
            s.push(s.last().unwrap() + c.1);
        }
        let mut kappa = vec![0.0; points.len()];
        for k in 1..points.len() - 1 {
            let turn = wrap(chord[k].0 - chord[k - 1].0);
            kappa[k] = turn / (0.5 * (chord[k].1 + chord[k - 1].1));
        }
        let total = *s.last().unwrap();
        let kappa_at = |q: f64| {
            let k = s.partition_point(|&v| v <= q).clamp(1, s.len() - 1);
            let f = (q - s[k - 1]) / (s[k] - s[k - 1]);
            kappa[k - 1] + (kappa[k] - kappa[k - 1]) * f
        };
        let mut b = Path::builder(points[0].0, points[0].1, chord[0].0);
        b.curve(total, kappa_at);
        Ok(b.build())
    }

    /// A path through waypoints (x, y) \[m\] as drawn: the natural cubic spline through every
    /// point (x and y each a C² cubic in the chord length, zero curvature at the ends), so its
    /// curvature is continuous and it passes through each waypoint, cutting no corner; tabulated
    /// at [`TABLE_STEP`] in arc length, each sample's position, heading and curvature from the
    /// spline itself (no integration: no drift). Bounded as [`Path::from_waypoints`].
    ///
    /// A corner drawn sharp stays sharp: the spline turns through it at the waypoint, with a
    /// small radius — a vehicle that cannot follow it shows it by departing from the drawing.
    pub fn through_points(points: &[(f64, f64)]) -> Result<Path, PathError> {
        Path::from_waypoints_checked(points)?;
        let spline = Spline::through(&graded(points));
        Ok(spline.tabulated())
    }

    /// The bounds and checks of a waypoint path: at least two, at most [`MAX_WAYPOINTS`], within
    /// [`MAX_COORDINATE`], no two coinciding, at most [`MAX_LENGTH`] long.
    fn from_waypoints_checked(points: &[(f64, f64)]) -> Result<(), PathError> {
        if points.len() < 2 {
            return Err(PathError("a path needs at least two waypoints".into()));
        }
        if points.len() > MAX_WAYPOINTS {
            return Err(PathError(format!(
                "{} waypoints: a path has at most {MAX_WAYPOINTS}",
                points.len()
            )));
        }
        if let Some(k) = points
            .iter()
            .position(|p| !(p.0.abs() <= MAX_COORDINATE && p.1.abs() <= MAX_COORDINATE))
        {
            return Err(PathError(format!(
                "waypoint {} = ({}, {}) m lies beyond ±{} m of the start",
                k + 1,
                short(points[k].0),
                short(points[k].1),
                short(MAX_COORDINATE)
            )));
        }
        let mut length = 0.0;
        for (k, w) in points.windows(2).enumerate() {
            let l = libm::hypot(w[1].0 - w[0].0, w[1].1 - w[0].1);
            if l < 1e-6 {
                return Err(PathError(format!(
                    "waypoints {} and {} coincide",
                    k + 1,
                    k + 2
                )));
            }
            length += l;
        }
        if length > MAX_LENGTH {
            return Err(PathError(format!(
                "the waypoints make a path {} km long; a path is at most {} km",
                short(length / 1e3),
                short(MAX_LENGTH / 1e3)
            )));
        }
        Ok(())
    }

    /// Length \[m\].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The point at arc length `s` \[m\]; beyond the ends, on the end tangents.
    pub fn at(&self, s: f64) -> PathPoint {
        // A station that is not a number is taken as the start, never as an index.
        let s = if s.is_nan() { 0.0 } else { s };
        if s <= 0.0 {
            let p = self
                .pieces
                .first()
                .map_or(PathPoint::default(), |(_, q)| q.at(0.0));
            return along(
                &PathPoint {
                    curvature: 0.0,
                    ..p
                },
                s,
            );
        }
        if s >= self.length {
            let (s0, last) = self.pieces.last().expect("a path has pieces");
            let p = last.at(self.length - s0);
            return along(
                &PathPoint {
                    curvature: 0.0,
                    ..p
                },
                s - self.length,
            );
        }
        let k = self.pieces.partition_point(|(s0, _)| *s0 <= s) - 1;
        let (s0, piece) = &self.pieces[k];
        piece.at(s - s0)
    }

    /// Arc length and signed lateral offset (left positive) of the point of the path nearest
    /// to (x, y), searched within `window` \[m\] of `hint` \[m\].
    pub fn project(&self, x: f64, y: f64, hint: f64, window: f64) -> (f64, f64) {
        // A point that moved little since the hint was found (a trajectory's next sample)
        // converges by Newton from the hint alone; the scan is for the rest.
        if let Some(s) = self
            .newton(x, y, hint)
            .filter(|s| (s - hint).abs() < 0.5 * window)
        {
            return (s, self.offset_at(x, y, s));
        }
        let mut best = (hint, f64::INFINITY);
        let n = (2.0 * window / 0.25).ceil() as usize;
        for k in 0..=n {
            let s = hint - window + k as f64 * (2.0 * window / n as f64);
            let p = self.at(s);
            let d = libm::hypot(x - p.x, y - p.y);
            if d < best.1 {
                best = (s, d);
            }
        }
        // Refine from the nearest sample.
        let s = self.newton(x, y, best.0).unwrap_or(best.0);
        (s, self.offset_at(x, y, s))
    }

    /// Newton's method on the tangential offset of (x, y) from the path, from station `s`:
    /// the station where the offset is normal to the path, if it converges in 20 steps.
    fn newton(&self, x: f64, y: f64, mut s: f64) -> Option<f64> {
        for _ in 0..20 {
            let p = self.at(s);
            let (dx, dy) = (x - p.x, y - p.y);
            let (sn, c) = libm::sincos(p.heading);
            let t = dx * c + dy * sn;
            let e = -dx * sn + dy * c;
            let step = t / (1.0 - p.curvature * e);
            if !step.is_finite() {
                return None;
            }
            s += step;
            if step.abs() < 1e-12 {
                return Some(s);
            }
        }
        None
    }

    /// Signed lateral offset (left positive) of (x, y) from the path's point at station `s`.
    fn offset_at(&self, x: f64, y: f64, s: f64) -> f64 {
        let p = self.at(s);
        -(x - p.x) * libm::sin(p.heading) + (y - p.y) * libm::cos(p.heading)
    }

    /// The parallel path at lateral offset `d` \[m\] (left positive): every point moved by d
    /// along the left normal, curvature κ/(1 − κd), arc length rescaled by (1 − κd). An offset
    /// that reaches a centre of curvature (κd ≥ 1) is an error.
    pub fn offset(&self, d: f64) -> Result<Path, PathError> {
        let shift = |p: &PathPoint| -> Result<PathPoint, PathError> {
            let f = 1.0 - p.curvature * d;
            if f <= 0.0 {
                return Err(PathError(format!(
                    "an offset of {d} m reaches the centre of a curve of radius {:.3} m",
                    1.0 / p.curvature.abs()
                )));
            }
            Ok(PathPoint {
                x: p.x - d * libm::sin(p.heading),
                y: p.y + d * libm::cos(p.heading),
                heading: p.heading,
                curvature: p.curvature / f,
            })
        };
        let mut pieces = Vec::with_capacity(self.pieces.len());
        let mut s0 = 0.0;
        for (_, piece) in &self.pieces {
            let q = match piece {
                Piece::Arc { start, length } => Piece::Arc {
                    start: shift(start)?,
                    length: length * (1.0 - start.curvature * d),
                },
                Piece::Table { points, .. } => {
                    // Rescale the stations by the local (1 − κd), then resample uniformly.
                    let shifted: Vec<PathPoint> =
                        points.iter().map(&shift).collect::<Result<_, _>>()?;
                    let length = piece.length();
                    let n = points.len() - 1;
                    let ds_old = length / n as f64;
                    let mut s_new = vec![0.0];
                    for k in 0..n {
                        let f0 = 1.0 - points[k].curvature * d;
                        let f1 = 1.0 - points[k + 1].curvature * d;
                        s_new.push(s_new[k] + 0.5 * (f0 + f1) * ds_old);
                    }
                    let total = s_new[n];
                    let ds = total / n as f64;
                    let resampled = (0..=n)
                        .map(|j| {
                            let target = j as f64 * ds;
                            let k = s_new.partition_point(|&v| v <= target).clamp(1, n);
                            let f = (target - s_new[k - 1]) / (s_new[k] - s_new[k - 1]);
                            let (a, b) = (&shifted[k - 1], &shifted[k]);
                            PathPoint {
                                x: a.x + (b.x - a.x) * f,
                                y: a.y + (b.y - a.y) * f,
                                heading: a.heading + (b.heading - a.heading) * f,
                                curvature: a.curvature + (b.curvature - a.curvature) * f,
                            }
                        })
                        .collect();
                    Piece::Table {
                        ds,
                        points: resampled,
                    }
                }
            };
            let l = q.length();
            pieces.push((s0, q));
            s0 += l;
        }
        Ok(Path { pieces, length: s0 })
    }

    /// The mirror image in the X axis (left turns become right turns).
    pub fn mirrored(&self) -> Path {
        let m = |p: &PathPoint| PathPoint {
            x: p.x,
            y: -p.y,
            heading: -p.heading,
            curvature: -p.curvature,
        };
        Path {
            pieces: self
                .pieces
                .iter()
                .map(|(s0, piece)| {
                    let q = match piece {
                        Piece::Arc { start, length } => Piece::Arc {
                            start: m(start),
                            length: *length,
                        },
                        Piece::Table { ds, points } => Piece::Table {
                            ds: *ds,
                            points: points.iter().map(m).collect(),
                        },
                    };
                    (*s0, q)
                })
                .collect(),
            length: self.length,
        }
    }
}

/// Growth of the spacing of the points [`graded`] adds along a long segment, from each end.
const GRADING: f64 = 1.5;

/// `points` with points added along every segment much longer than its neighbours: spaced
/// like the neighbouring chord at each end, growing by [`GRADING`] towards the middle. A cubic
/// spline through points a few metres apart at a curve and then one 60 m away swings metres
/// off the straight between; through the graded points it keeps the straight straight (the
/// points lie on it) and the curve as its own points draw it.
fn graded(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let n = points.len();
    let chord =
        |k: usize| libm::hypot(points[k + 1].0 - points[k].0, points[k + 1].1 - points[k].1);
    let mut out = Vec::with_capacity(n);
    for k in 0..n - 1 {
        out.push(points[k]);
        let l = chord(k);
        let before = (k > 0).then(|| chord(k - 1));
        let after = (k + 2 < n).then(|| chord(k + 1));
        let start = before.or(after).unwrap_or(l);
        let end = after.or(before).unwrap_or(l);
        // Distances from this segment's start of the points added from each end.
        let from = |first: f64| {
            let (mut d, mut step, mut v) = (first, first, Vec::new());
            while d < 0.5 * l - 0.5 * step {
                v.push(d);
                step *= GRADING;
                d += step;
            }
            v
        };
        let mut at: Vec<f64> = from(start);
        at.extend(from(end).into_iter().rev().map(|d| l - d));
        let (a, b) = (points[k], points[k + 1]);
        out.extend(
            at.into_iter()
                .map(|d| (a.0 + (b.0 - a.0) * d / l, a.1 + (b.1 - a.1) * d / l)),
        );
    }
    out.push(points[n - 1]);
    out
}

/// A natural cubic spline through points, x(t) and y(t) in the chord length t
/// ([`Path::through_points`]).
struct Spline {
    /// Knots: cumulative chord length \[m\].
    t: Vec<f64>,
    /// The points.
    p: Vec<(f64, f64)>,
    /// Second derivatives at the knots, of x and of y.
    m: Vec<(f64, f64)>,
}

impl Spline {
    /// The natural spline (zero second derivative at both ends) through `p`: the tridiagonal
    /// system of the C² conditions solved by the Thomas algorithm, O(n).
    fn through(p: &[(f64, f64)]) -> Spline {
        let n = p.len();
        let mut t = vec![0.0; n];
        for k in 1..n {
            t[k] = t[k - 1] + libm::hypot(p[k].0 - p[k - 1].0, p[k].1 - p[k - 1].1);
        }
        let mut m = vec![(0.0, 0.0); n];
        if n > 2 {
            // h_{k−1} M_{k−1} + 2 (h_{k−1} + h_k) M_k + h_k M_{k+1} = 6 (Δ_k − Δ_{k−1}).
            let h = |k: usize| t[k + 1] - t[k];
            let slope = |k: usize| {
                let d = h(k);
                ((p[k + 1].0 - p[k].0) / d, (p[k + 1].1 - p[k].1) / d)
            };
            let (mut c, mut d) = (vec![0.0; n], vec![(0.0, 0.0); n]);
            for k in 1..n - 1 {
                let (a, b, cc) = (h(k - 1), 2.0 * (h(k - 1) + h(k)), h(k));
                let (s1, s0) = (slope(k), slope(k - 1));
                let r = (6.0 * (s1.0 - s0.0), 6.0 * (s1.1 - s0.1));
                let (cp, dp) = (c[k - 1], d[k - 1]);
                let denom = b - a * cp;
                c[k] = cc / denom;
                d[k] = ((r.0 - a * dp.0) / denom, (r.1 - a * dp.1) / denom);
            }
            for k in (1..n - 1).rev() {
                let next = m[k + 1];
                m[k] = (d[k].0 - c[k] * next.0, d[k].1 - c[k] * next.1);
            }
        }
        Spline {
            t,
            p: p.to_vec(),
            m,
        }
    }

    /// Position, first and second derivative in t at parameter `u` of interval `k`.
    fn eval(&self, k: usize, u: f64) -> [(f64, f64); 3] {
        let h = self.t[k + 1] - self.t[k];
        let (a, b) = ((self.t[k + 1] - u) / h, (u - self.t[k]) / h);
        let (p0, p1, m0, m1) = (self.p[k], self.p[k + 1], self.m[k], self.m[k + 1]);
        let coord = |y0: f64, y1: f64, s0: f64, s1: f64| {
            let v = a * y0 + b * y1 + ((a * a * a - a) * s0 + (b * b * b - b) * s1) * h * h / 6.0;
            let d1 =
                (y1 - y0) / h + ((1.0 - 3.0 * a * a) * s0 + (3.0 * b * b - 1.0) * s1) * h / 6.0;
            let d2 = a * s0 + b * s1;
            (v, d1, d2)
        };
        let x = coord(p0.0, p1.0, m0.0, m1.0);
        let y = coord(p0.1, p1.1, m0.1, m1.1);
        [(x.0, y.0), (x.1, y.1), (x.2, y.2)]
    }

    /// The point of interval `k` at `u`: position, heading and curvature.
    fn point(&self, k: usize, u: f64) -> PathPoint {
        let [r, d1, d2] = self.eval(k, u);
        let speed2 = d1.0 * d1.0 + d1.1 * d1.1;
        PathPoint {
            x: r.0,
            y: r.1,
            heading: libm::atan2(d1.1, d1.0),
            curvature: (d1.0 * d2.1 - d1.1 * d2.0) / (speed2 * speed2.sqrt()),
        }
    }

    /// Tabulated at [`TABLE_STEP`] in arc length: the arc length of each interval by
    /// Gauss–Legendre on sub-steps, each table point found by inverting it.
    fn tabulated(&self) -> Path {
        // Sub-steps of about a tenth of the table step, the arc length at each by 3-point
        // Gauss–Legendre on |r'(t)|.
        let gauss = [
            (-(0.6f64).sqrt(), 5.0 / 9.0),
            (0.0, 8.0 / 9.0),
            ((0.6f64).sqrt(), 5.0 / 9.0),
        ];
        let mut knots: Vec<(usize, f64, f64)> = vec![(0, self.t[0], 0.0)]; // (interval, u, s)
        let mut s = 0.0;
        for k in 0..self.t.len() - 1 {
            let h = self.t[k + 1] - self.t[k];
            let n = ((h / (0.1 * TABLE_STEP)).ceil() as usize).clamp(1, 1_000_000);
            for j in 0..n {
                let (u0, u1) = (
                    self.t[k] + h * j as f64 / n as f64,
                    self.t[k] + h * (j + 1) as f64 / n as f64,
                );
                let (mid, half) = (0.5 * (u0 + u1), 0.5 * (u1 - u0));
                for (x, w) in gauss {
                    let d1 = self.eval(k, mid + half * x)[1];
                    s += w * half * libm::hypot(d1.0, d1.1);
                }
                knots.push((k, u1, s));
            }
        }
        let length = s;
        let n = ((length / TABLE_STEP).ceil() as usize).max(1);
        let ds = length / n as f64;
        let mut points = Vec::with_capacity(n + 1);
        let mut j = 0;
        for i in 0..=n {
            let target = i as f64 * ds;
            while j + 2 < knots.len() && knots[j + 1].2 < target {
                j += 1;
            }
            let (a, b) = (knots[j], knots[j + 1]);
            // Interval and parameter: linear in s between the sub-steps (a tenth of the step).
            let f = ((target - a.2) / (b.2 - a.2)).clamp(0.0, 1.0);
            let (k, u) = if a.0 == b.0 {
                (b.0, a.1 + f * (b.1 - a.1))
            } else {
                // `a` closes interval a.0 at its last knot; b lies in the next one.
                (b.0, self.t[b.0] + f * (b.1 - self.t[b.0]))
            };
            let mut q = self.point(k, u);
            // Headings unwrapped along the path, as an integrated table has them.
            if let Some(prev) = points.last() {
                let prev: &PathPoint = prev;
                q.heading = prev.heading + wrap(q.heading - prev.heading);
            }
            points.push(q);
        }
        Path {
            pieces: vec![(0.0, Piece::Table { ds, points })],
            length,
        }
    }
}

/// An angle wrapped to [−π, π]: a − 2π·round(a/2π), odd in a and exact for |a| < π.
pub fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    a - tau * (a / tau).round()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Least distance from (x, y) to the path's table (every sample) \[m\].
    fn distance_to(p: &Path, x: f64, y: f64) -> f64 {
        let n = (p.length() / 0.01).ceil() as usize;
        (0..=n)
            .map(|k| {
                let q = p.at(p.length() * k as f64 / n as f64);
                libm::hypot(q.x - x, q.y - y)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_path_through_points_passes_through_each_and_follows_a_drawn_circle() {
        // A 90° corner drawn with three points: the path passes through the corner and ends at
        // the last point (the smoothed polyline of `from_waypoints` cut it by metres).
        let corner = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)];
        let p = Path::through_points(&corner).unwrap();
        for &(x, y) in &corner {
            assert!(distance_to(&p, x, y) < 0.01, "({x}, {y})");
        }
        let end = p.at(p.length());
        assert!(libm::hypot(end.x - 100.0, end.y - 100.0) < 1e-9, "{end:?}");
        let smoothed = Path::from_waypoints(&corner).unwrap();
        assert!(distance_to(&smoothed, 100.0, 0.0) > 10.0);
        // A circle of R 20 m drawn every 2 m (chords whose sagitta is 25 mm): on the circle
        // within 2 mm and curvature 1/R within 0.5 % six knots from the ends (the natural end
        // condition's error decays by 2 − √3 a knot), within 1 cm at the ends
        // (where the natural spline's curvature goes to zero), heading continuous.
        let r = 20.0;
        let n = (r * PI / 2.0).ceil() as usize;
        let pts: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let a = PI * k as f64 / n as f64;
                (r * libm::sin(a), r * (1.0 - libm::cos(a)))
            })
            .collect();
        let c = Path::through_points(&pts).unwrap();
        assert!((c.length() - PI * r).abs() < 0.01, "{}", c.length());
        let mut last = c.at(0.0).heading;
        for k in 0..=200 {
            let q = c.at(c.length() * k as f64 / 200.0);
            let off = (libm::hypot(q.x, q.y - r) - r).abs();
            assert!(off < 0.01, "{q:?}");
            if (40..=160).contains(&k) {
                assert!(off < 2e-3, "{q:?}");
                assert!((q.curvature * r - 1.0).abs() < 5e-3, "{q:?}");
            }
            assert!((q.heading - last).abs() < 0.05);
            last = q.heading;
        }
        // A straight line is exact, and the bounds are those of the waypoint polyline.
        let s = Path::through_points(&[(0.0, 0.0), (3.0, 4.0), (6.0, 8.0)]).unwrap();
        assert!((s.length() - 10.0).abs() < 1e-9);
        assert!(s.at(5.0).curvature.abs() < 1e-12);
        assert!(Path::through_points(&[(0.0, 0.0), (0.0, 0.0)]).is_err());
        assert!(Path::through_points(&[(0.0, 0.0)]).is_err());
    }

    #[test]
    fn straight_arc_straight_is_continuous_and_exact() {
        let p = Path::builder(0.0, 0.0, 0.0)
            .straight(10.0)
            .arc(12.5, FRAC_PI_2)
            .straight(5.0)
            .build();
        assert!((p.length() - (15.0 + 12.5 * FRAC_PI_2)).abs() < 1e-12);
        let end = p.at(p.length());
        assert!((end.x - 22.5).abs() < 1e-12 && (end.y - 17.5).abs() < 1e-12);
        assert!((end.heading - FRAC_PI_2).abs() < 1e-12);
        let mid = p.at(10.0 + 12.5 * FRAC_PI_2 / 2.0);
        let r = libm::hypot(mid.x - 10.0, mid.y - 12.5);
        assert!((r - 12.5).abs() < 1e-12 && (mid.curvature - 0.08).abs() < 1e-15);
        // Past the end: on the tangent.
        let beyond = p.at(p.length() + 3.0);
        assert!((beyond.x - 22.5).abs() < 1e-12 && (beyond.y - 20.5).abs() < 1e-12);
    }

    #[test]
    fn a_tabulated_circle_closes_on_itself() {
        let mut b = Path::builder(0.0, 0.0, 0.0);
        b.curve(2.0 * PI * 10.0, |_| 0.1);
        let p = b.build();
        // Simpson at 5 cm steps: a few 1e-8 m over the 63 m circumference.
        let end = p.at(p.length());
        assert!(end.x.abs() < 1e-7 && end.y.abs() < 1e-7, "{end:?}");
        let q = p.at(5.0 * PI + 0.013);
        assert!((libm::hypot(q.x, q.y - 10.0) - 10.0).abs() < 1e-8);
    }

    #[test]
    fn clothoid_curvature_is_linear_and_heading_its_integral() {
        let p = Path::builder(0.0, 0.0, 0.0).clothoid(20.0, 0.1).build();
        let q = p.at(10.0);
        assert!((q.curvature - 0.05).abs() < 1e-12);
        assert!((q.heading - 0.5 * 0.05 * 10.0).abs() < 1e-12);
        assert!((p.at(20.0).heading - 1.0).abs() < 1e-12);
    }

    #[test]
    fn projection_finds_offset_and_station() {
        let p = Path::builder(0.0, 0.0, 0.0)
            .straight(10.0)
            .arc(12.5, FRAC_PI_2)
            .build();
        // A point 0.3 m outside the arc halfway round.
        let a = FRAC_PI_2 / 2.0;
        let (x, y) = (10.0 + 12.8 * libm::sin(a), 12.5 - 12.8 * libm::cos(a));
        let (s, e) = p.project(x, y, 15.0, 10.0);
        assert!((s - (10.0 + 12.5 * a)).abs() < 1e-9, "{s}");
        assert!((e + 0.3).abs() < 1e-9, "{e}");
    }

    #[test]
    fn waypoints_of_a_circle_give_its_curvature() {
        let pts: Vec<(f64, f64)> = (0..=90)
            .map(|k| {
                let a = (k as f64).to_radians();
                (20.0 * libm::sin(a), 20.0 - 20.0 * libm::cos(a))
            })
            .collect();
        let p = Path::from_waypoints(&pts).unwrap();
        let q = p.at(p.length() / 2.0);
        assert!((q.curvature - 0.05).abs() < 1e-3, "{}", q.curvature);
        assert!(Path::from_waypoints(&[(0.0, 0.0)]).is_err());
        assert!(Path::from_waypoints(&[(0.0, 0.0), (0.0, 0.0)]).is_err());
    }

    #[test]
    fn offsets_are_parallel() {
        let p = Path::builder(0.0, 0.0, 0.0)
            .straight(10.0)
            .arc(12.5, FRAC_PI_2)
            .build();
        // 1 m to the left: inside the left turn, radius 11.5 m.
        let q = p.offset(1.0).unwrap();
        assert!((q.length() - (10.0 + 11.5 * FRAC_PI_2)).abs() < 1e-12);
        let end = q.at(q.length());
        assert!((end.x - (10.0 + 11.5)).abs() < 1e-12 && (end.y - 12.5).abs() < 1e-12);
        assert!(p.offset(13.0).is_err());
        // A tabulated circle offset outwards keeps its centre.
        let mut b = Path::builder(0.0, 0.0, 0.0);
        b.curve(10.0, |_| 0.1);
        let q = b.build().offset(-2.0).unwrap();
        let m = q.at(q.length() / 2.0);
        assert!((libm::hypot(m.x, m.y - 10.0) - 12.0).abs() < 1e-6, "{m:?}");
        assert!((m.curvature - 1.0 / 12.0).abs() < 1e-9);
    }

    #[test]
    fn mirroring_flips_the_turn() {
        let p = Path::builder(0.0, 0.0, 0.0)
            .straight(5.0)
            .arc(10.0, 1.0)
            .build();
        let m = p.mirrored();
        let (a, b) = (p.at(12.0), m.at(12.0));
        assert_eq!((a.x, a.y, a.heading), (b.x, -b.y, -b.heading));
    }
}
