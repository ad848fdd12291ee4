//! The path-following driver (`driver/path.rs`) resolved against a combination: its
//! reference point on the towing unit and the frame of the path.

use crate::chain::Vec2;
use crate::driver::{PathFollower, ReferencePoint};
use crate::scalar::Scalar;
use crate::vehicle::Combination;

/// The path follower resolved against a combination.
#[derive(Debug, Clone)]
pub(super) struct Follower {
    pub(super) law: PathFollower,
    /// Steering wheelbase L \[m\].
    pub(super) wheelbase: f64,
    /// Nominal reference point relative to the steer-axle centre (unit frame) \[m\].
    pub(super) relative: Vec2,
    /// Reference point at t = 0 (world): the origin of the path's frame \[m\].
    pub(super) origin: Vec2,
    /// Steer-axle station (unit frame, relative to the CoG) \[m\].
    pub(super) axle_x: f64,
    /// Outer steer tyre: wheel index, pivot, offset to its outer edge (signed) \[m\].
    pub(super) edge: Option<(usize, Vec2, f64)>,
    /// Body corner (unit frame) \[m\].
    pub(super) corner: Option<Vec2>,
}

impl Follower {
    /// # Panics
    /// If the towing unit has no driver-steered axle (the manoeuvres check this first).
    pub(super) fn new(c: &Combination, law: &PathFollower) -> Self {
        let (k, wheelbase) = c
            .driver_axle()
            .expect("a path follower needs a driver-steered axle on the towing unit");
        let u = &c.units[0];
        let a = &u.axles[k];
        let (edge, corner) = match law.reference {
            ReferencePoint::SteerAxleCentre => (None, None),
            ReferencePoint::OuterSteerTyreEdge { side } => {
                let w = c
                    .wheels
                    .iter()
                    .position(|w| w.unit == 0 && w.axle == k && w.side == side)
                    .expect("the steer axle has a wheel on each side");
                let sg = side.sign();
                (
                    Some((
                        w,
                        [a.x, sg * a.half_track],
                        sg * (a.scrub_radius + a.dual_spacing / 2.0 + a.wheel.width / 2.0),
                    )),
                    None,
                )
            }
            ReferencePoint::OuterFrontCorner { side } => {
                (None, Some([u.body.front, side.sign() * u.body.half_width]))
            }
        };
        let mut f = Follower {
            law: law.clone(),
            wheelbase,
            relative: [0.0; 2],
            origin: [0.0; 2],
            axle_x: a.x,
            edge,
            corner,
        };
        let p0 = f.point(&vec![0.0f64; c.wheels.len()]);
        f.relative = [p0[0] - a.x, p0[1]];
        f.origin = p0;
        f
    }

    /// The reference point in the unit frame for road-wheel angles `steer` (per wheel).
    pub(super) fn point<T: Scalar>(&self, steer: &[T]) -> Vec2 {
        if let Some((w, pivot, offset)) = self.edge {
            let (sd, cd) = libm::sincos(steer[w].re());
            crate::forces::contact_point(pivot, offset, sd, cd)
        } else if let Some(c) = self.corner {
            c
        } else {
            [self.axle_x, 0.0]
        }
    }
}
