//! The checker every validator reports to (errors, warnings, the idealised switch), its
//! common rules, and the plausible ranges of the file's fields.

use super::parse::line_of;
use crate::number::short;
use crate::vehicle::error::VehicleError;

pub(super) struct Checker<'a> {
    pub(super) file: &'a str,
    pub(super) src: &'a str,
    pub(super) errors: Vec<VehicleError>,
    pub(super) warnings: Vec<VehicleError>,
    /// Out-of-range values are warnings only (`idealised = true`).
    pub(super) idealised: bool,
}

/// A range of plausible values of a field (docs/vehicle-format.md, "Plausibility"): outside
/// `possible` the file is refused, outside `usual` it is accepted with a warning.
#[derive(Clone, Copy)]
pub(super) struct Plausible {
    pub(super) possible: (f64, f64),
    pub(super) usual: (f64, f64),
    pub(super) unit: &'static str,
}

pub(super) const fn plausible(
    possible: (f64, f64),
    usual: (f64, f64),
    unit: &'static str,
) -> Plausible {
    Plausible {
        possible,
        usual,
        unit,
    }
}

impl Checker<'_> {
    pub(super) fn at(&self, path: &str, message: String) -> VehicleError {
        VehicleError {
            file: self.file.to_string(),
            line: line_of(self.src, path),
            column: None,
            path: path.to_string(),
            message,
        }
    }

    /// Records a broken rule at `path`.
    pub(super) fn fail(&mut self, path: &str, message: String) {
        let e = self.at(path, message);
        self.errors.push(e);
    }

    /// Records a value outside its physical range: an error, or a warning in an idealised
    /// file.
    pub(super) fn implausible(&mut self, path: &str, message: String) {
        if self.idealised {
            self.warn(path, format!("{message} (accepted: the file is idealised)"));
        } else {
            self.fail(path, message);
        }
    }

    /// Records something unusual but possible at `path`.
    pub(super) fn warn(&mut self, path: &str, message: String) {
        let e = self.at(path, message);
        self.warnings.push(e);
    }

    /// Checks every optional field `(key, value, what, range)` of the table at `path` that the
    /// file gives.
    pub(super) fn plausible_optional(
        &mut self,
        path: &str,
        fields: &[(&str, Option<f64>, &str, Plausible)],
    ) {
        for &(key, v, what, range) in fields {
            if let Some(v) = v {
                self.plausible(&format!("{path}.{key}"), v, what, range);
            }
        }
    }

    /// Checks `v` against its plausible range, unless `path` already broke a rule.
    pub(super) fn plausible(&mut self, path: &str, v: f64, what: &str, range: Plausible) {
        if !v.is_finite() || self.errors.iter().any(|e| e.path == path) {
            return;
        }
        let Plausible {
            possible: (lo, hi),
            usual: (ulo, uhi),
            unit,
        } = range;
        if !(lo..=hi).contains(&v) {
            self.implausible(
                path,
                format!(
                    " = {}: {what} must lie within {} … {} {unit}",
                    short(v),
                    short(lo),
                    short(hi)
                ),
            );
        } else if !(ulo..=uhi).contains(&v) {
            self.warn(
                path,
                format!(
                    " = {}: {what} is unusual (usually {} … {} {unit})",
                    short(v),
                    short(ulo),
                    short(uhi)
                ),
            );
        }
    }

    /// A number must be finite; returns whether it is.
    pub(super) fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(path, format!(" = {}: must be a finite number", short(v)));
            false
        }
    }

    pub(super) fn positive(&mut self, path: &str, v: f64, what: &str) {
        if self.finite(path, v) && v <= 0.0 {
            self.fail(path, format!(" = {}: {what} must be positive", short(v)));
        }
    }

    pub(super) fn non_negative(&mut self, path: &str, v: f64, what: &str) {
        if self.finite(path, v) && v < 0.0 {
            self.fail(
                path,
                format!(" = {}: {what} must not be negative", short(v)),
            );
        }
    }

    /// A station must lie on the body, 0 … length.
    pub(super) fn on_body(&mut self, path: &str, x: f64, length: f64, what: &str) {
        if self.finite(path, x) && length.is_finite() && !(0.0..=length).contains(&x) {
            self.fail(
                path,
                format!(
                    " = {}: the {what} lies outside the unit's body (0 … {} m)",
                    short(x),
                    short(length)
                ),
            );
        }
    }
}

// Plausible ranges of the vehicle file's fields (docs/vehicle-format.md, "Plausibility").
pub(super) const MASS: Plausible = plausible((50.0, 2.0e5), (500.0, 6.0e4), "kg");
pub(super) const BODY_LENGTH: Plausible = plausible((0.5, 40.0), (1.5, 20.0), "m");
pub(super) const BODY_WIDTH: Plausible = plausible((0.5, 5.0), (1.8, 2.6), "m");
pub(super) const COG_HEIGHT: Plausible = plausible((0.0, 5.0), (0.3, 3.0), "m");
pub(super) const COUPLING_HEIGHT: Plausible = plausible((0.0, 3.0), (0.3, 1.6), "m");
pub(super) const HALF_TRACK: Plausible = plausible((0.2, 2.0), (0.6, 1.3), "m");
pub(super) const SCRUB_RADIUS: Plausible = plausible((0.0, 0.5), (0.0, 0.2), "m");
pub(super) const DUAL_SPACING: Plausible = plausible((0.05, 1.0), (0.25, 0.45), "m");
pub(super) const ROLL_STIFFNESS: Plausible = plausible((1.0, 1.0e9), (1.0e4, 5.0e7), "N·m/rad");
pub(super) const ROLL_CENTRE: Plausible = plausible((0.0, 3.0), (0.2, 1.5), "m");
pub(super) const STATIC_AXLE_LOAD: Plausible = plausible((10.0, 1.0e6), (1.0e3, 2.0e5), "N");
pub(super) const ROLL_DAMPING: Plausible = plausible((0.0, 1.0e7), (5.0e3, 5.0e5), "N·m·s/rad");
pub(super) const UNSPRUNG_MASS: Plausible = plausible((10.0, 5.0e3), (300.0, 2.5e3), "kg");
pub(super) const UNSPRUNG_HEIGHT: Plausible = plausible((0.05, 2.0), (0.3, 0.8), "m");
pub(super) const UNSPRUNG_INERTIA: Plausible = plausible((1.0, 1.0e4), (100.0, 3.0e3), "kg·m²");
pub(super) const ROLL_INERTIA: Plausible = plausible((10.0, 1.0e6), (500.0, 2.0e5), "kg·m²");
pub(super) const FIFTH_WHEEL_ROLL: Plausible =
    plausible((1.0e3, 1.0e10), (1.0e6, 1.0e8), "N·m/rad");
pub(super) const ROLL_LASH: Plausible = plausible((0.0, 10.0), (0.0, 3.0), "°");
pub(super) const VERTICAL_STIFFNESS: Plausible = plausible((1.0e4, 1.0e8), (3.0e5, 2.0e6), "N/m");
pub(super) const BRAKE_TORQUE: Plausible = plausible((0.0, 1.0e6), (0.0, 1.0e5), "N·m");
pub(super) const STEER_WHEELBASE: Plausible = plausible((0.5, 30.0), (1.5, 15.0), "m");
pub(super) const COMMAND_RATIO: Plausible = plausible((-10.0, 10.0), (-2.0, 2.0), "");
pub(super) const CASTOR_TRAIL: Plausible = plausible((1e-3, 1.0), (0.02, 0.4), "m");
pub(super) const CENTRING: Plausible = plausible((0.0, 1.0e8), (0.0, 1.0e6), "N·m/rad");
pub(super) const STEER_DAMPING: Plausible = plausible((0.0, 1.0e7), (0.0, 1.0e5), "N·m·s/rad");
pub(super) const LOCK_SPEED: Plausible = plausible((0.0, 200.0), (0.0, 100.0), "km/h");
pub(super) const LOAD_SHARE: Plausible = plausible((1e-3, 1e3), (0.05, 50.0), "");
pub(super) const FRICTION: Plausible = plausible((1e-3, 3.0), (0.05, 1.5), "");
pub(super) const CORNERING: Plausible = plausible((100.0, 1.0e7), (2.0e4, 2.0e6), "N/rad");
pub(super) const SLIP_STIFFNESS: Plausible = plausible((100.0, 1.0e8), (2.0e4, 5.0e6), "N");
pub(super) const NOMINAL_LOAD: Plausible = plausible((10.0, 2.0e5), (1.0e3, 6.0e4), "N");
pub(super) const ROLLING_RADIUS: Plausible = plausible((0.1, 2.0), (0.25, 0.7), "m");
pub(super) const TYRE_WIDTH: Plausible = plausible((0.05, 1.5), (0.15, 0.5), "m");
pub(super) const SPIN_INERTIA: Plausible = plausible((1e-3, 1.0e3), (1.0, 100.0), "kg·m²");
pub(super) const ROLLING_RESISTANCE: Plausible = plausible((0.0, 0.1), (0.0, 0.02), "");
/// Relaxation lengths: 0 (no lag) or this.
pub(super) const RELAXATION: Plausible = plausible((0.02, 10.0), (0.1, 3.0), "m");
/// Radius of gyration √(I/m) over the body length.
pub(super) const GYRATION: Plausible = plausible((0.02, 1.0), (0.1, 0.6), "× the body length");
/// A unit's mass over the whole combination's.
pub(super) const MASS_SHARE: f64 = 1e-3;
/// Below this share of the combination's mass a unit's mass draws a warning.
pub(super) const MASS_SHARE_USUAL: f64 = 0.02;
