//! How far the driven path departs from the drawn one (`docs/scenes.md`, "Verdict rules"): the
//! largest distance of the reference point from the drawn polyline while it is on the path.
//! A vehicle whose reference point leaves the drawing by more than [`TOLERANCE`] did not follow
//! the path as drawn, and its clearances are of another path: its verdict says so.

use crate::chain::Vec2;
use rstar::primitives::{GeomWithData, Line};
use rstar::{PointDistance, RTree};

/// The most the reference point may depart from the drawn path and still have followed it
/// \[m\]: the driver's tracking and a drawing's own chords (a 2 m chord on R 12.5 m is 4 cm off
/// its arc) stay well inside it; a corner cut or a loop run wide does not.
pub const TOLERANCE: f64 = 0.25;

/// The largest departure of a run from its drawn path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Departure {
    /// Distance of the reference point from the drawn polyline \[m\].
    pub distance: f64,
    /// Station along the drawn polyline of the point nearest it \[m\].
    pub station: f64,
    /// Time \[s\].
    pub time: f64,
    /// Where the reference point was (scene frame) \[m\].
    pub at: Vec2,
}

impl Departure {
    /// Whether the run followed the drawn path: departed by at most [`TOLERANCE`].
    pub fn followed(&self) -> bool {
        self.distance <= TOLERANCE
    }
}

/// The drawn polyline, indexed for nearest-segment queries.
pub struct Drawn {
    tree: RTree<GeomWithData<Line<[f64; 2]>, usize>>,
    points: Vec<Vec2>,
    /// Station of each vertex \[m\].
    stations: Vec<f64>,
}

impl Drawn {
    /// The polyline through `points` (at least two).
    pub fn new(points: &[Vec2]) -> Drawn {
        let segments = points
            .windows(2)
            .enumerate()
            .map(|(k, w)| GeomWithData::new(Line::new(w[0], w[1]), k))
            .collect();
        let mut stations = vec![0.0];
        for w in points.windows(2) {
            let last = *stations.last().expect("starts with 0");
            stations.push(last + libm::hypot(w[1][0] - w[0][0], w[1][1] - w[0][1]));
        }
        Drawn {
            tree: RTree::bulk_load(segments),
            points: points.to_vec(),
            stations,
        }
    }

    /// (distance \[m\], station \[m\]) of the polyline's point nearest `p`.
    pub fn nearest(&self, p: Vec2) -> (f64, f64) {
        let seg = self
            .tree
            .nearest_neighbor(p)
            .expect("a polyline has a segment");
        let k = seg.data;
        let a = self.points[k];
        let foot = seg.geom().nearest_point(&p);
        let along = libm::hypot(foot[0] - a[0], foot[1] - a[1]);
        (seg.distance_2(&p).sqrt(), self.stations[k] + along)
    }
}

/// The largest departure of the samples `(time, point)` from `drawn`; `None` without samples.
pub fn departure(
    drawn: &Drawn,
    samples: impl IntoIterator<Item = (f64, Vec2)>,
) -> Option<Departure> {
    let mut worst: Option<Departure> = None;
    for (time, at) in samples {
        let (distance, station) = drawn.nearest(at);
        if worst.is_none_or(|w| distance > w.distance) {
            worst = Some(Departure {
                distance,
                station,
                time,
                at,
            });
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_distance_is_to_the_nearest_segment_and_the_station_along_it() {
        let d = Drawn::new(&[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]);
        assert_eq!(d.nearest([5.0, 2.0]), (2.0, 5.0));
        let (dist, station) = d.nearest([12.0, 4.0]);
        assert!((dist - 2.0).abs() < 1e-12 && (station - 14.0).abs() < 1e-12);
        let w = departure(
            &d,
            [(0.0, [1.0, 0.1]), (1.0, [9.0, 0.3]), (2.0, [10.1, 5.0])],
        )
        .unwrap();
        assert_eq!((w.time, w.followed()), (1.0, false));
        assert!((w.distance - 0.3).abs() < 1e-12);
    }
}
