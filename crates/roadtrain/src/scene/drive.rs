//! Driving a scene's path (`docs/scenes.md`): the path follower drives one path of the scene
//! at a constant speed or slowing for its curves, and the clearance measure checks the swept tyre and body envelopes
//! against every kerb, obstacle and overrun area.
//!
//! Backing along a path (`DriveSpec::reverse`), the reversing driver keeps the last unit's
//! effective axle on it instead.
//!
//! The simulation runs in the driver's frame (the reference point starts at the origin
//! heading +X, `driver/follow.rs`; reversing, the towing unit faces +X and the path leaves
//! along −X); the path is carried into that frame by the rigid motion
//! that takes its first point to the origin and its first direction to +X, and the results are
//! placed back in the scene by the inverse ([`Placement`]).

use super::{Scene, SceneError, ScenePath};
use crate::driver::{
    Path, PathFollower, ReferencePoint, ReverseLaw, Reverser, SpeedControl, SpeedProfile,
    SteerInput,
};
use crate::kinematics::KinematicChain;
use crate::manoeuvre::overall_length;
use crate::measure::clearance::{clearances, Clearances, Placement};
use crate::measure::departure::{departure, Departure, Drawn};
use crate::measure::reversing::{reversing, Reversing};
use crate::measure::Geometry;
use crate::sim::{simulate, Inputs, Settings};
use crate::trajectory::{StopReason, Trajectory};
use crate::vehicle::Combination;

/// What to drive.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveSpec {
    /// The id of the scene's path.
    pub path: String,
    /// Speed held along it \[m/s\].
    pub speed: f64,
    /// The towing unit's point that follows the path.
    pub reference: ReferencePoint,
    /// Slow down for curves: `speed` becomes the most the driver goes, and the target along
    /// the path is [`SpeedProfile::comfortable`] for this (`None`: `speed` all the way).
    pub comfort: Option<Comfort>,
    /// Back along the path: it is the last unit's effective axle's, in its direction
    /// of travel, followed by the reversing driver (`driver/reverse.rs`); `reference` and
    /// `comfort` do not apply.
    pub reverse: bool,
}

/// A comfortable driver's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comfort {
    /// Lateral acceleration kept in curves \[m/s²\].
    pub lateral: f64,
    /// Deceleration before curves \[m/s²\].
    pub deceleration: f64,
}

/// Acceleration after a curve of a comfortable driver of a heavy combination \[m/s²\].
pub const COMFORT_ACCELERATION: f64 = 0.5;

/// One vehicle driven through a scene.
#[derive(Debug, Clone)]
pub struct Drive {
    /// Simulation frame → scene.
    pub placement: Placement,
    /// The path in the simulation frame (the driver's).
    pub path: Path,
    /// The recorded run.
    pub trajectory: Trajectory,
    /// The clearances, if the run completed (a run that did not gives no verdict).
    pub clearances: Option<Clearances>,
    /// Backing along the path: the reversing measures (`measure/reversing.rs`), if the run
    /// completed.
    pub reversing: Option<Reversing>,
    /// Driving forwards: the reference point's largest departure from the drawn path while on
    /// it (`measure/departure.rs`), if the run completed. (Backing is judged by the reversing
    /// measures' tracking error.)
    pub departure: Option<Departure>,
}

impl Drive {
    /// Whether the run reached the end of the path.
    pub fn completed(&self) -> bool {
        self.trajectory.stop == StopReason::EndTime
    }

    /// The verdict: `Some(true)` when the run completed, followed the drawn path (within
    /// [`crate::measure::departure::TOLERANCE`]) and met no conflict, `None` when it did not
    /// complete.
    pub fn fits(&self) -> Option<bool> {
        self.clearances
            .as_ref()
            .map(|c| c.conflicts.is_empty() && self.followed_path())
    }

    /// Whether the reference point stayed within the tolerance of the drawn path (a backing
    /// run, or one that did not complete, has no departure: true).
    pub fn followed_path(&self) -> bool {
        self.departure.is_none_or(|d| d.followed())
    }
}

/// The rigid motion scene → driver frame of `path`, and the path in the driver's frame.
pub fn driver_path(path: &ScenePath) -> Result<(Placement, Path), SceneError> {
    driver_path_facing(path, false)
}

/// [`driver_path`]; `backwards`: for a reversing run, whose towing unit faces against the
/// path's direction (the driver's frame has +X opposite the path's first direction).
fn driver_path_facing(path: &ScenePath, backwards: bool) -> Result<(Placement, Path), SceneError> {
    let pts: Vec<[f64; 2]> = path.line.coords().map(|c| [c.x, c.y]).collect();
    let p0 = pts[0];
    let error = |e: crate::driver::PathError| SceneError(format!("path `{}`: {e}", path.id));
    // The path's first direction: the tangent of the curve through the drawn points (which a
    // rotation carries along: the spline of rotated points is the rotated spline).
    let moved: Vec<(f64, f64)> = pts.iter().map(|p| (p[0] - p0[0], p[1] - p0[1])).collect();
    let mut heading = Path::through_points(&moved).map_err(error)?.at(0.0).heading;
    if backwards {
        heading += std::f64::consts::PI;
    }
    let (s, c) = libm::sincos(heading);
    let local: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - p0[0], p[1] - p0[1]);
            (c * x + s * y, -s * x + c * y)
        })
        .collect();
    let driver = Path::through_points(&local).map_err(error)?;
    Ok((
        Placement {
            from: [0.0, 0.0],
            origin: p0,
            heading,
        },
        driver,
    ))
}

/// The inputs and settings of driving `spec` through `scene` with `c`, the path in the
/// driver's frame and its placement.
pub fn prepare(
    c: &Combination,
    scene: &Scene,
    spec: &DriveSpec,
) -> Result<(Inputs, Settings, Placement), SceneError> {
    let path = scene.require_path(&spec.path)?;
    let length = overall_length(c);
    if path.length() < length {
        return Err(SceneError(format!(
            "path `{}` is {:.1} m long, shorter than `{}` ({length:.2} m): draw it from an \
             approach at least as long as the vehicle",
            path.id,
            path.length(),
            c.name
        )));
    }
    if !(spec.speed > 0.0 && spec.speed.is_finite()) {
        return Err(SceneError(format!(
            "speed {} m/s: must be positive",
            spec.speed
        )));
    }
    if c.driver_axle().is_none() {
        return Err(SceneError(format!(
            "`{}` has no driver-steered axle on its towing unit to follow a path with",
            c.name
        )));
    }
    if !c.units.iter().any(|u| u.axles.iter().any(|a| a.driven)) {
        return Err(SceneError(format!(
            "`{}` has no driven axle to hold the speed with",
            c.name
        )));
    }
    if spec.reverse {
        return prepare_reversing(c, spec, path);
    }
    let (placement, driver) = driver_path(path)?;
    if let Some(c) = spec.comfort {
        if !(c.lateral > 0.0
            && c.lateral.is_finite()
            && c.deceleration > 0.0
            && c.deceleration.is_finite())
        {
            return Err(SceneError(format!(
                "comfort limits {} m/s² lateral, {} m/s² deceleration: must be positive",
                c.lateral, c.deceleration
            )));
        }
    }
    let profile = spec.comfort.map(|c| {
        SpeedProfile::comfortable(
            &driver,
            spec.speed,
            c.lateral,
            c.deceleration,
            COMFORT_ACCELERATION,
        )
    });
    // Time for the reference point to cover the path, plus 5 % for the outer edge.
    let duration = 1.05
        * profile
            .as_ref()
            .map_or(driver.length() / spec.speed, |p| p.duration());
    let start = profile.as_ref().map_or(spec.speed, |p| p.at(0.0));
    let mut settings = Settings::new(duration);
    // A sample every 5 cm of travel or finer.
    settings.output_interval = (0.05 / spec.speed).clamp(0.002, 0.05);
    let mut follower = PathFollower::new(driver, spec.reference);
    follower.speed_profile = profile;
    let inputs = Inputs {
        driver: Some(follower),
        ..Inputs::new(
            SteerInput::Constant { angle: 0.0 },
            SpeedControl::Hold { target: spec.speed },
            start,
        )
    };
    Ok((inputs, settings, placement))
}

/// [`prepare`] for backing along `path`.
fn prepare_reversing(
    c: &Combination,
    spec: &DriveSpec,
    path: &ScenePath,
) -> Result<(Inputs, Settings, Placement), SceneError> {
    if spec.comfort.is_some() {
        return Err(SceneError(
            "slowing for curves does not apply to reversing: the reversing driver holds its speed"
                .into(),
        ));
    }
    let (placement, driver) = driver_path_facing(path, true)?;
    let error = |e: String| SceneError(format!("path `{}`: {e}", path.id));
    let chain = KinematicChain::new(c).map_err(error)?;
    let law = ReverseLaw::new(chain, &Reverser::new(driver.clone())).map_err(error)?;
    let mut settings = Settings::new(law.duration(spec.speed));
    settings.output_interval = (0.05 / spec.speed).clamp(0.002, 0.05);
    settings.hinge_limits = law.limits;
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold {
            target: -spec.speed,
        },
        -spec.speed,
    );
    inputs.reverse = Some(law);
    Ok((inputs, settings, placement))
}

/// Drives `spec` through `scene` with `c` and checks the clearances.
pub fn drive(c: &Combination, scene: &Scene, spec: &DriveSpec) -> Result<Drive, SceneError> {
    let (inputs, settings, mut placement) = prepare(c, scene, spec)?;
    let trajectory = simulate(c, &inputs, &settings);
    // The driver's frame has its origin at the reference point's start.
    placement.from = [
        trajectory.get("driver_ref_x_m")[0],
        trajectory.get("driver_ref_y_m")[0],
    ];
    let completed = trajectory.stop == StopReason::EndTime;
    let reversing = inputs
        .reverse
        .as_ref()
        .filter(|_| completed)
        .and_then(|law| reversing(&trajectory, &law.limits[..c.n_units() - 1]));
    let path = match (inputs.driver, inputs.reverse) {
        (Some(d), _) => d.path,
        (None, Some(r)) => r.reverser.path,
        (None, None) => unreachable!("prepare sets a driver"),
    };
    let scene_path = scene.path(&spec.path).expect("checked in prepare");
    let clearances = completed.then(|| {
        let g = Geometry::new(c, &trajectory);
        clearances(&g, &placement, scene, scene_path, trajectory.get("t_s"))
    });
    let departure = (completed && !spec.reverse)
        .then(|| departure_of(&trajectory, &placement, scene_path, path.length()))
        .flatten();
    Ok(Drive {
        placement,
        path,
        trajectory,
        clearances,
        reversing,
        departure,
    })
}

/// The reference point's largest departure from the drawn `path` over the samples whose
/// station lies on the driver's path (0 to `length`): past its end the driver runs on along
/// the end tangent, which is not a departure.
fn departure_of(
    t: &Trajectory,
    placement: &Placement,
    path: &ScenePath,
    length: f64,
) -> Option<Departure> {
    let (x, y, s) = (
        t.column("driver_ref_x_m")?,
        t.column("driver_ref_y_m")?,
        t.column("driver_station_m")?,
    );
    let drawn: Vec<[f64; 2]> = path.line.coords().map(|c| [c.x, c.y]).collect();
    let drawn = Drawn::new(&drawn);
    let time = t.get("t_s");
    departure(
        &drawn,
        (0..t.len())
            .filter(|&k| (0.0..=length).contains(&s[k]))
            .map(|k| (time[k], placement.place([x[k], y[k]]))),
    )
}
