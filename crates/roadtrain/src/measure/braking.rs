//! Stopping distance (UN R13 Annex 4 §1.1.3: the distance covered from the moment the driver
//! begins to actuate the control to the standstill): the towing unit's path length from the
//! first brake application's start to the end of a run that stopped.

use crate::trajectory::Trajectory;

/// The path length of the towing unit from `start` \[s\] on, fed sample by sample (a
/// streamed run keeps no samples); the segment that straddles `start` counts its share.
#[derive(Debug, Clone, Copy)]
pub struct StoppingDistance {
    start: f64,
    last: Option<(f64, f64, f64)>,
    /// The distance so far \[m\].
    pub distance: f64,
}

impl StoppingDistance {
    /// From the brake application at `start` \[s\].
    pub fn from(start: f64) -> Self {
        StoppingDistance {
            start,
            last: None,
            distance: 0.0,
        }
    }

    /// One sample: time \[s\] and the towing unit's position \[m\].
    pub fn add(&mut self, t: f64, x: f64, y: f64) {
        if let Some((t0, x0, y0)) = self.last {
            if t > self.start && t > t0 {
                let share = ((t - self.start) / (t - t0)).min(1.0);
                self.distance += share * libm::hypot(x - x0, y - y0);
            }
        }
        self.last = Some((t, x, y));
    }
}

/// The stopping distance of a recorded run from `start` \[s\] to its end \[m\].
pub fn stopping_distance(t: &Trajectory, start: f64) -> f64 {
    let (time, x, y) = (t.get("t_s"), t.get("unit0_x_m"), t.get("unit0_y_m"));
    let mut d = StoppingDistance::from(start);
    for k in 0..time.len() {
        d.add(time[k], x[k], y[k]);
    }
    d.distance
}
