//! Reading a vehicle file: TOML → [`VehicleSpec`] → validation → [`Combination`].
//!
//! Every broken rule is reported, all at once, as `file:line: path = value: rule`, where the
//! line is that of the offending key in the file (found from the parser's spans).

// Input-driven code: the builder indexes only vectors it sized from the validated file; the
// loader is fuzzed (fuzz/fuzz_targets/vehicle_loader.rs) and mutation-tested
// (tests/campaign.rs).

use std::fmt;

use toml::de::{DeTable, DeValue};

use std::collections::BTreeMap;

use super::spec::{
    AxleSpec, CouplingSpec, LoadModelKind, LoadsSpec, LongitudinalForces, PowertrainSpec,
    SpeedControlSpec, SpeedLawKind, SteeringKind, TyreLayout, TyreModelKind, TyreSpec, VehicleSpec,
};
use super::{
    Aero, Axle, Body, Combination, Coupling, SelfSteering, Side, Steering, Unit, Wheel, WheelData,
};
use crate::chain::MAX_UNITS;
use crate::driver::SpeedLaw;
use crate::loads::{static_loads, LoadSolve, LoadTransfer, UnitStatics, GRAVITY};
use crate::number::short;
use crate::powertrain::Powertrain;
use crate::tyre::{curve, BrushTyre, LinearFriction, LinearTyre, MagicFormula, Tyre};

/// One problem with a vehicle file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VehicleError {
    /// File name as given by the caller.
    pub file: String,
    /// 1-based line of the offending key, if known.
    pub line: Option<usize>,
    /// 1-based column, given for syntax and type errors.
    pub column: Option<usize>,
    /// Field path, e.g. `units[1].axles[0].x_m` (empty for the whole file).
    pub path: String,
    /// What is wrong, with the value where there is one.
    pub message: String,
}

impl fmt::Display for VehicleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        if self.path.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}{}", self.path, self.message)
        }
    }
}

/// All the problems found in one vehicle file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct VehicleErrors(pub Vec<VehicleError>);

impl fmt::Display for VehicleErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, e) in self.0.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

/// Parses, validates and builds a combination from TOML text. `file` names the source in
/// messages. Tyre files are looked up among the shipped tyres ([`super::presets::tyre_file`]).
pub fn from_toml(src: &str, file: &str) -> Result<Combination, VehicleErrors> {
    from_toml_with(src, file, &|name| {
        super::presets::tyre_file(name)
            .map(str::to_string)
            .ok_or_else(|| format!("no shipped tyre file `{name}`"))
    })
}

/// Reads tyre property files named in a vehicle file: the text, or why it cannot be read.
pub type TyreSource<'a> = &'a dyn Fn(&str) -> Result<String, String>;

/// As [`from_toml`], with `tyres` supplying the text of each `.tir` file named.
pub fn from_toml_with(
    src: &str,
    file: &str,
    tyres: TyreSource,
) -> Result<Combination, VehicleErrors> {
    // A byte-order mark is not part of the text; a NUL byte means it is not text at all.
    let src = src.strip_prefix('\u{feff}').unwrap_or(src);
    if let Some(at) = src.find('\0') {
        return Err(VehicleErrors(vec![VehicleError {
            file: file.to_string(),
            line: Some(line_col(src, at).0),
            column: None,
            path: String::new(),
            message: format!("a NUL byte at byte {at}: this is not a text file"),
        }]));
    }
    let spec = parse(src, file)?;
    let mut ctx = Checker {
        file,
        src,
        errors: Vec::new(),
        warnings: Vec::new(),
        idealised: spec.idealised,
    };
    validate(&spec, &mut ctx);
    validate_plausibility(&spec, &mut ctx);
    if !ctx.errors.is_empty() {
        return Err(VehicleErrors(ctx.errors));
    }
    let mut c = build(spec, tyres, &mut ctx).map_err(|()| VehicleErrors(ctx.errors.clone()))?;
    c.warnings = ctx.warnings;
    Ok(c)
}

fn parse(src: &str, file: &str) -> Result<VehicleSpec, VehicleErrors> {
    let located = |span: Option<std::ops::Range<usize>>, path: String, message: String| {
        let (line, column) = match span {
            Some(s) => {
                let (l, c) = line_col(src, s.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        VehicleErrors(vec![VehicleError {
            file: file.to_string(),
            line,
            column,
            path,
            message,
        }])
    };
    let de = toml::de::Deserializer::parse(src)
        .map_err(|e| located(e.span(), String::new(), e.message().to_string()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let inner = e.into_inner();
        let sep = if path.is_empty() { "" } else { ": " };
        located(inner.span(), path, format!("{sep}{}", inner.message()))
    })
}

/// 1-based line and column of byte offset `at`.
fn line_col(src: &str, at: usize) -> (usize, usize) {
    let before = &src[..at.min(src.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
    (line, column)
}

/// Line of the key at `path` (`units[1].axles[0].x_m`), or of the deepest part that exists.
fn line_of(src: &str, path: &str) -> Option<usize> {
    let doc = DeTable::parse(src).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut best: Option<usize> = None;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, rest)) => (k, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let (k, v) = table.get_key_value(key)?;
        best = Some(line_col(src, k.span().start).0);
        let mut value = v.get_ref();
        if let Some(i) = index {
            let DeValue::Array(items) = value else {
                return best;
            };
            let item = items.get(i)?;
            best = Some(line_col(src, item.span().start).0);
            value = item.get_ref();
        }
        match value {
            DeValue::Table(t) => table = t,
            _ => return best,
        }
    }
    best
}

struct Checker<'a> {
    file: &'a str,
    src: &'a str,
    errors: Vec<VehicleError>,
    warnings: Vec<VehicleError>,
    /// Out-of-range values are warnings only (`idealised = true`).
    idealised: bool,
}

/// A range of plausible values of a field (docs/vehicle-format.md, "Plausibility"): outside
/// `possible` the file is refused, outside `usual` it is accepted with a warning.
#[derive(Clone, Copy)]
struct Plausible {
    possible: (f64, f64),
    usual: (f64, f64),
    unit: &'static str,
}

const fn plausible(possible: (f64, f64), usual: (f64, f64), unit: &'static str) -> Plausible {
    Plausible {
        possible,
        usual,
        unit,
    }
}

impl Checker<'_> {
    fn at(&self, path: &str, message: String) -> VehicleError {
        VehicleError {
            file: self.file.to_string(),
            line: line_of(self.src, path),
            column: None,
            path: path.to_string(),
            message,
        }
    }

    /// Records a broken rule at `path`.
    fn fail(&mut self, path: &str, message: String) {
        let e = self.at(path, message);
        self.errors.push(e);
    }

    /// Records a value outside its physical range: an error, or a warning in an idealised
    /// file.
    fn implausible(&mut self, path: &str, message: String) {
        if self.idealised {
            self.warn(path, format!("{message} (accepted: the file is idealised)"));
        } else {
            self.fail(path, message);
        }
    }

    /// Records something unusual but possible at `path`.
    fn warn(&mut self, path: &str, message: String) {
        let e = self.at(path, message);
        self.warnings.push(e);
    }

    /// Checks every optional field `(key, value, what, range)` of the table at `path` that the
    /// file gives.
    fn plausible_optional(&mut self, path: &str, fields: &[(&str, Option<f64>, &str, Plausible)]) {
        for &(key, v, what, range) in fields {
            if let Some(v) = v {
                self.plausible(&format!("{path}.{key}"), v, what, range);
            }
        }
    }

    /// Checks `v` against its plausible range, unless `path` already broke a rule.
    fn plausible(&mut self, path: &str, v: f64, what: &str, range: Plausible) {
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
    fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(path, format!(" = {}: must be a finite number", short(v)));
            false
        }
    }

    fn positive(&mut self, path: &str, v: f64, what: &str) {
        if self.finite(path, v) && v <= 0.0 {
            self.fail(path, format!(" = {}: {what} must be positive", short(v)));
        }
    }

    fn non_negative(&mut self, path: &str, v: f64, what: &str) {
        if self.finite(path, v) && v < 0.0 {
            self.fail(
                path,
                format!(" = {}: {what} must not be negative", short(v)),
            );
        }
    }

    /// A station must lie on the body, 0 … length.
    fn on_body(&mut self, path: &str, x: f64, length: f64, what: &str) {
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

/// The run setting a validated `loads` table stands for.
fn load_model_of(l: LoadsSpec) -> LoadSolve {
    match l.model {
        LoadModelKind::Static => LoadSolve::Static,
        LoadModelKind::Lagged => LoadSolve::Lagged {
            time_constant: l.time_constant_s.unwrap_or(0.02),
            corrections: l.corrections.unwrap_or(1),
        },
        LoadModelKind::Iterated => LoadSolve::Iterated {
            tolerance: l.tolerance_n.unwrap_or(1e-3),
        },
    }
}

/// The `loads` table: each key only with the model it belongs to, values in range.
fn validate_loads(l: &LoadsSpec, ctx: &mut Checker) {
    let model = match l.model {
        LoadModelKind::Static => "static",
        LoadModelKind::Lagged => "lagged",
        LoadModelKind::Iterated => "iterated",
    };
    for (key, present, owner) in [
        (
            "time_constant_s",
            l.time_constant_s.is_some(),
            LoadModelKind::Lagged,
        ),
        (
            "corrections",
            l.corrections.is_some(),
            LoadModelKind::Lagged,
        ),
        (
            "tolerance_n",
            l.tolerance_n.is_some(),
            LoadModelKind::Iterated,
        ),
    ] {
        if present && l.model != owner {
            ctx.fail(
                &format!("loads.{key}"),
                format!(": does not apply to model = \"{model}\""),
            );
        }
    }
    if let Some(tau) = l.time_constant_s {
        ctx.positive("loads.time_constant_s", tau, "the load lag's time constant");
        ctx.plausible(
            "loads.time_constant_s",
            tau,
            "the load lag's time constant",
            plausible((1e-4, 10.0), (0.005, 0.2), "s"),
        );
    }
    if let Some(k) = l.corrections {
        if k > 10 {
            ctx.fail(
                "loads.corrections",
                format!(" = {k}: at most 10 correction passes"),
            );
        }
    }
    if let Some(tol) = l.tolerance_n {
        ctx.positive("loads.tolerance_n", tol, "the load tolerance");
    }
}

/// The `speed_control` table: gains positive (k_i with `pi` only), one force limit.
fn validate_speed_control(s: &SpeedControlSpec, ctx: &mut Checker) {
    if let Some(kp) = s.kp_1_s {
        ctx.positive("speed_control.kp_1_s", kp, "the proportional gain");
    }
    match (s.law, s.ki_1_s2) {
        (SpeedLawKind::P, Some(_)) => ctx.fail(
            "speed_control.ki_1_s2",
            ": does not apply to law = \"p\" (a P controller has no integral)".into(),
        ),
        (SpeedLawKind::Pi, Some(ki)) => {
            ctx.non_negative("speed_control.ki_1_s2", ki, "the integral gain")
        }
        _ => {}
    }
    if let (Some(_), Some(_)) = (s.max_acceleration_m_s2, s.max_force_n) {
        ctx.fail(
            "speed_control.max_force_n",
            ": give one force limit, max_acceleration_m_s2 or max_force_n".into(),
        );
    }
    if let Some(a) = s.max_acceleration_m_s2 {
        ctx.positive("speed_control.max_acceleration_m_s2", a, "the force limit");
    }
    if let Some(f) = s.max_force_n {
        ctx.positive("speed_control.max_force_n", f, "the force limit");
    }
}

/// The `powertrain` table: a torque curve of increasing speeds, gears decreasing, speeds in
/// order (idle < launch, downshift < upshift ≤ the curve's last speed), shift points that a
/// gear step cannot cross at once, and driven axles to drive.
fn validate_powertrain(spec: &VehicleSpec, p: &PowertrainSpec, ctx: &mut Checker) {
    let at = |key: &str| format!("powertrain.{key}");
    let curve = &p.torque_curve_rpm_n_m;
    if curve.len() < 2 {
        ctx.fail(
            &at("torque_curve_rpm_n_m"),
            ": needs at least two [rpm, N·m] points".into(),
        );
    }
    for (k, pt) in curve.iter().enumerate() {
        let path = format!("powertrain.torque_curve_rpm_n_m[{k}]");
        if ctx.finite(&path, pt[0]) && ctx.finite(&path, pt[1]) {
            if pt[0] <= 0.0 || pt[1] < 0.0 {
                ctx.fail(
                    &path,
                    format!(
                        " = [{}, {}]: speeds must be positive and torques not negative",
                        short(pt[0]),
                        short(pt[1])
                    ),
                );
            }
            if k > 0 && pt[0] <= curve[k - 1][0] {
                ctx.fail(
                    &path,
                    format!(
                        ": speed {} rpm does not increase on {} rpm",
                        short(pt[0]),
                        short(curve[k - 1][0])
                    ),
                );
            }
        }
    }
    let max_rpm = curve.last().map_or(f64::INFINITY, |pt| pt[0]);
    let rpm = plausible((1.0, 2.0e4), (300.0, 4000.0), "rpm");
    ctx.plausible(&at("idle_rpm"), p.idle_rpm, "the idle speed", rpm);
    ctx.plausible(&at("launch_rpm"), p.launch_rpm, "the launch speed", rpm);
    ctx.plausible(&at("upshift_rpm"), p.upshift_rpm, "the upshift speed", rpm);
    ctx.plausible(
        &at("downshift_rpm"),
        p.downshift_rpm,
        "the downshift speed",
        rpm,
    );
    ctx.positive(&at("inertia_kg_m2"), p.inertia_kg_m2, "the engine inertia");
    // Plausibility (docs/vehicle-format.md, "Plausibility"): a heavy-vehicle engine gives up
    // to about 3 500 N·m and has 1–6 kg·m² with its flywheel; its gearbox up to 18 gears.
    for (k, pt) in curve.iter().enumerate() {
        ctx.plausible(
            &format!("powertrain.torque_curve_rpm_n_m[{k}]"),
            pt[1],
            "the engine torque",
            plausible((0.0, 1.0e5), (0.0, 5000.0), "N·m"),
        );
    }
    ctx.plausible(
        &at("inertia_kg_m2"),
        p.inertia_kg_m2,
        "the engine inertia",
        plausible((1.0e-3, 1.0e3), (0.3, 20.0), "kg·m²"),
    );
    ctx.plausible(
        &at("clutch_capacity_n_m"),
        p.clutch_capacity_n_m,
        "the clutch capacity",
        plausible((0.0, 2.0e5), (0.0, 1.0e4), "N·m"),
    );
    let gears = p.gear_ratios.len();
    if gears > 40 {
        ctx.implausible(
            &at("gear_ratios"),
            format!(": {gears} gears: a gearbox has at most 40"),
        );
    } else if gears > 24 {
        ctx.warn(
            &at("gear_ratios"),
            format!(": {gears} gears is unusual (usually 1 … 24)"),
        );
    }
    ctx.non_negative(&at("drag_torque_n_m"), p.drag_torque_n_m, "the drag torque");
    if let Some(t) = p.shift_brake_torque_n_m {
        ctx.non_negative(&at("shift_brake_torque_n_m"), t, "the shift brake torque");
    }
    ctx.positive(
        &at("clutch_capacity_n_m"),
        p.clutch_capacity_n_m,
        "the clutch capacity",
    );
    ctx.non_negative(
        &at("clutch_engagement_s"),
        p.clutch_engagement_s,
        "the engagement time",
    );
    ctx.non_negative(&at("shift_time_s"), p.shift_time_s, "the shift time");
    for (key, v) in [
        ("torque_ramp_down_s", p.torque_ramp_down_s),
        ("torque_ramp_up_s", p.torque_ramp_up_s),
    ] {
        if let Some(v) = v {
            if ctx.finite(&at(key), v) && !(0.05..=2.0).contains(&v) {
                ctx.fail(
                    &at(key),
                    format!(
                        " = {}: must lie in 0.05 … 2 s (an automated gearbox ramps the torque; a step cut rings the driveline, and with the drive tyres slipping the gearbox then hunts between two gears)",
                        short(v)
                    ),
                );
            }
        }
    }
    ctx.positive(
        &at("final_drive_ratio"),
        p.final_drive_ratio,
        "the final-drive ratio",
    );
    if let Some(e) = p.final_drive_efficiency {
        ctx.plausible(
            &at("final_drive_efficiency"),
            e,
            "the efficiency",
            plausible((0.5, 1.0), (0.85, 1.0), "-"),
        );
    }
    if p.launch_rpm <= p.idle_rpm {
        ctx.fail(
            &at("launch_rpm"),
            format!(
                " = {}: must exceed idle_rpm = {}",
                short(p.launch_rpm),
                short(p.idle_rpm)
            ),
        );
    }
    if p.downshift_rpm >= p.upshift_rpm {
        ctx.fail(
            &at("downshift_rpm"),
            format!(
                " = {}: must lie below upshift_rpm = {}",
                short(p.downshift_rpm),
                short(p.upshift_rpm)
            ),
        );
    }
    if p.upshift_rpm > max_rpm {
        ctx.fail(
            &at("upshift_rpm"),
            format!(
                " = {}: beyond the torque curve's last speed {} rpm",
                short(p.upshift_rpm),
                short(max_rpm)
            ),
        );
    }
    let ratios = &p.gear_ratios;
    if ratios.is_empty() {
        ctx.fail(&at("gear_ratios"), ": needs at least one gear".into());
    }
    for (k, &r) in ratios.iter().enumerate() {
        let path = format!("powertrain.gear_ratios[{k}]");
        ctx.positive(&path, r, "a gear ratio");
        if k > 0 && r >= ratios[k - 1] {
            ctx.fail(
                &path,
                format!(
                    " = {}: gears must decrease (gear {} is {})",
                    short(r),
                    k,
                    short(ratios[k - 1])
                ),
            );
        } else if k > 0 && p.upshift_rpm * r / ratios[k - 1] <= p.downshift_rpm {
            ctx.fail(
                &path,
                format!(
                    " = {}: shifting up from gear {k} at {} rpm would land at {} rpm, below downshift_rpm = {} (the gearbox would hunt): widen the shift speeds or close the step",
                    short(r),
                    short(p.upshift_rpm),
                    short(p.upshift_rpm * r / ratios[k - 1]),
                    short(p.downshift_rpm)
                ),
            );
        }
    }
    if let Some(e) = &p.gear_efficiencies {
        if e.len() != ratios.len() {
            ctx.fail(
                &at("gear_efficiencies"),
                format!(": {} values for {} gears", e.len(), ratios.len()),
            );
        }
        for (k, &x) in e.iter().enumerate() {
            ctx.plausible(
                &format!("powertrain.gear_efficiencies[{k}]"),
                x,
                "the efficiency",
                plausible((0.5, 1.0), (0.9, 1.0), "-"),
            );
        }
    }
    if let Some(k) = p.traction_control_share {
        ctx.plausible(
            &at("traction_control_share"),
            k,
            "the traction-control share",
            plausible((0.1, 1.0), (0.8, 1.0), "-"),
        );
        if p.traction_control == Some(false) {
            ctx.fail(
                &at("traction_control_share"),
                ": has no effect with traction_control = false".into(),
            );
        }
    }
    if let Some(g) = p.start_gear {
        if g == 0 || g > ratios.len() {
            ctx.fail(
                &at("start_gear"),
                format!(" = {g}: gears are 1 … {}", ratios.len()),
            );
        }
    }
    if !spec.units.iter().any(|u| u.axles.iter().any(|a| a.driven)) {
        ctx.fail(
            "powertrain",
            ": the vehicle has no driven axle for it to drive".into(),
        );
    }
    if spec.longitudinal_forces == LongitudinalForces::Applied {
        ctx.fail(
            "powertrain",
            ": needs longitudinal_forces = \"wheel_spin\" (it drives spinning hubs)".into(),
        );
    }
}

/// Static axle loads given directly: on every axle or on none, each positive.
fn validate_given_loads(spec: &VehicleSpec, ctx: &mut Checker) {
    let axles = || {
        spec.units.iter().enumerate().flat_map(|(i, u)| {
            u.axles.iter().enumerate().map(move |(k, a)| {
                (
                    format!("units[{i}].axles[{k}].static_load_n"),
                    a.static_load_n,
                )
            })
        })
    };
    if axles().all(|(_, n)| n.is_none()) {
        return;
    }
    for (path, n) in axles() {
        match n {
            Some(n) => ctx.positive(&path, n, "the static axle load"),
            None => ctx.fail(
                &path,
                ": missing: give every axle's static load, or none (then statics decide)".into(),
            ),
        }
    }
}

fn validate(spec: &VehicleSpec, ctx: &mut Checker) {
    if spec.name.trim().is_empty() {
        ctx.fail("name", " = \"\": the vehicle needs a name".into());
    }
    if let Some(l) = &spec.loads {
        validate_loads(l, ctx);
    }
    if let Some(sc) = &spec.speed_control {
        validate_speed_control(sc, ctx);
    }
    validate_given_loads(spec, ctx);
    if let Some(p) = &spec.powertrain {
        validate_powertrain(spec, p, ctx);
    }
    if spec.longitudinal_forces == LongitudinalForces::Applied {
        for (i, u) in spec.units.iter().enumerate() {
            for (k, a) in u.axles.iter().enumerate() {
                let model = a.tyre.spec().model;
                if model != TyreModelKind::Linear {
                    ctx.fail(
                        &format!("units[{i}].axles[{k}].tyre.model"),
                        format!(
                            " = \"{}\": longitudinal_forces = \"applied\" needs linear tyres (their slip is set to deliver the applied force)",
                            match model {
                                TyreModelKind::Brush => "brush",
                                _ => "magic_formula",
                            }
                        ),
                    );
                }
            }
        }
    }
    if spec.units.is_empty() {
        ctx.fail("units", ": a combination needs at least one unit".into());
    }
    let n = spec.units.len();
    for (i, u) in spec.units.iter().enumerate() {
        let p = format!("units[{i}]");
        if u.name.trim().is_empty() {
            ctx.fail(
                &format!("{p}.name"),
                " = \"\": every unit needs a name".into(),
            );
        }
        if spec.units[..i].iter().any(|o| o.name == u.name) {
            ctx.fail(
                &format!("{p}.name"),
                format!(" = \"{}\": unit names must be unique", u.name),
            );
        }
        ctx.positive(&format!("{p}.mass_kg"), u.mass_kg, "the mass");
        ctx.positive(
            &format!("{p}.yaw_inertia_kg_m2"),
            u.yaw_inertia_kg_m2,
            "the yaw inertia",
        );
        ctx.positive(
            &format!("{p}.body.length_m"),
            u.body.length_m,
            "the body length",
        );
        ctx.positive(
            &format!("{p}.body.width_m"),
            u.body.width_m,
            "the body width",
        );
        ctx.non_negative(
            &format!("{p}.cog_height_m"),
            u.cog_height_m,
            "the CoG height",
        );
        let len = u.body.length_m;
        ctx.on_body(&format!("{p}.cog_x_m"), u.cog_x_m, len, "centre of gravity");
        if let Some(a) = &u.aero {
            ctx.positive(
                &format!("{p}.aero.drag_area_m2"),
                a.drag_area_m2,
                "the drag area",
            );
            ctx.plausible(
                &format!("{p}.aero.drag_area_m2"),
                a.drag_area_m2,
                "the drag area",
                plausible((0.0, 50.0), (0.5, 12.0), "m²"),
            );
            ctx.on_body(
                &format!("{p}.aero.x_m"),
                a.x_m,
                len,
                "point of action of the drag",
            );
            ctx.positive(
                &format!("{p}.aero.air_density_kg_m3"),
                a.air_density_kg_m3,
                "the air density",
            );
            // Air on a road: about 0.9 (3 000 m up) to 1.5 (−40 °C at sea level).
            ctx.plausible(
                &format!("{p}.aero.air_density_kg_m3"),
                a.air_density_kg_m3,
                "the air density",
                plausible((0.0, 3.0), (0.9, 1.5), "kg/m³"),
            );
        }

        validate_couplings(spec, i, ctx);
        for (name, c) in [
            ("front_coupling", &u.front_coupling),
            ("rear_coupling", &u.rear_coupling),
        ] {
            if let Some(c) = c {
                ctx.on_body(&format!("{p}.{name}.x_m"), c.x_m, len, "coupling");
                ctx.non_negative(
                    &format!("{p}.{name}.height_m"),
                    c.height_m,
                    "the coupling height",
                );
            }
        }

        if u.axles.is_empty() {
            ctx.fail(
                &format!("{p}.axles"),
                ": a unit needs at least one axle".into(),
            );
        }
        for (k, a) in u.axles.iter().enumerate() {
            validate_axle(&format!("{p}.axles[{k}]"), a, i, n, len, ctx);
        }
    }
}

// Plausible ranges of the vehicle file's fields (docs/vehicle-format.md, "Plausibility").
const MASS: Plausible = plausible((50.0, 2.0e5), (500.0, 6.0e4), "kg");
const BODY_LENGTH: Plausible = plausible((0.5, 40.0), (1.5, 20.0), "m");
const BODY_WIDTH: Plausible = plausible((0.5, 5.0), (1.8, 2.6), "m");
const COG_HEIGHT: Plausible = plausible((0.0, 5.0), (0.3, 3.0), "m");
const COUPLING_HEIGHT: Plausible = plausible((0.0, 3.0), (0.3, 1.6), "m");
const HALF_TRACK: Plausible = plausible((0.2, 2.0), (0.6, 1.3), "m");
const SCRUB_RADIUS: Plausible = plausible((0.0, 0.5), (0.0, 0.2), "m");
const DUAL_SPACING: Plausible = plausible((0.05, 1.0), (0.25, 0.45), "m");
const ROLL_STIFFNESS: Plausible = plausible((1.0, 1.0e9), (1.0e4, 5.0e7), "N·m/rad");
const ROLL_CENTRE: Plausible = plausible((0.0, 3.0), (0.2, 1.5), "m");
const BRAKE_TORQUE: Plausible = plausible((0.0, 1.0e6), (0.0, 1.0e5), "N·m");
const STEER_WHEELBASE: Plausible = plausible((0.5, 30.0), (1.5, 15.0), "m");
const COMMAND_RATIO: Plausible = plausible((-10.0, 10.0), (-2.0, 2.0), "");
const CASTOR_TRAIL: Plausible = plausible((1e-3, 1.0), (0.02, 0.4), "m");
const CENTRING: Plausible = plausible((0.0, 1.0e8), (0.0, 1.0e6), "N·m/rad");
const STEER_DAMPING: Plausible = plausible((0.0, 1.0e7), (0.0, 1.0e5), "N·m·s/rad");
const LOCK_SPEED: Plausible = plausible((0.0, 200.0), (0.0, 100.0), "km/h");
const LOAD_SHARE: Plausible = plausible((1e-3, 1e3), (0.05, 50.0), "");
const FRICTION: Plausible = plausible((1e-3, 3.0), (0.05, 1.5), "");
const CORNERING: Plausible = plausible((100.0, 1.0e7), (2.0e4, 2.0e6), "N/rad");
const SLIP_STIFFNESS: Plausible = plausible((100.0, 1.0e8), (2.0e4, 5.0e6), "N");
const NOMINAL_LOAD: Plausible = plausible((10.0, 2.0e5), (1.0e3, 6.0e4), "N");
const ROLLING_RADIUS: Plausible = plausible((0.1, 2.0), (0.25, 0.7), "m");
const TYRE_WIDTH: Plausible = plausible((0.05, 1.5), (0.15, 0.5), "m");
const SPIN_INERTIA: Plausible = plausible((1e-3, 1.0e3), (1.0, 100.0), "kg·m²");
const ROLLING_RESISTANCE: Plausible = plausible((0.0, 0.1), (0.0, 0.02), "");
/// Relaxation lengths: 0 (no lag) or this.
const RELAXATION: Plausible = plausible((0.02, 10.0), (0.1, 3.0), "m");
/// Radius of gyration √(I/m) over the body length.
const GYRATION: Plausible = plausible((0.02, 1.0), (0.1, 0.6), "× the body length");
/// A unit's mass over the whole combination's.
const MASS_SHARE: f64 = 1e-3;
/// Below this share of the combination's mass a unit's mass draws a warning.
const MASS_SHARE_USUAL: f64 = 0.02;

/// Physical ranges of every field, and the ratios between fields and units: impossible values
/// are errors, unusual ones warnings.
fn validate_plausibility(spec: &VehicleSpec, ctx: &mut Checker) {
    let n = spec.units.len();
    if n > MAX_UNITS {
        ctx.fail(
            "units",
            format!(": {n} units: a combination has at most {MAX_UNITS} (the towing unit and {} towed units)", MAX_UNITS - 1),
        );
    }
    let total: f64 = spec.units.iter().map(|u| u.mass_kg).sum();
    for (i, u) in spec.units.iter().enumerate() {
        let p = format!("units[{i}]");
        ctx.plausible(&format!("{p}.mass_kg"), u.mass_kg, "the mass", MASS);
        let q = format!("{p}.mass_kg");
        if total.is_finite() && u.mass_kg.is_finite() && !ctx.errors.iter().any(|e| e.path == q) {
            let share = u.mass_kg / total;
            if share < MASS_SHARE {
                ctx.implausible(&q, format!(" = {}: the unit carries {} of the combination's {} kg; below {} the chain's equations lose their precision", short(u.mass_kg), short(share), short(total), short(MASS_SHARE)));
            } else if share < MASS_SHARE_USUAL {
                ctx.warn(
                    &q,
                    format!(
                        " = {}: the unit carries only {} of the combination's {} kg",
                        short(u.mass_kg),
                        short(share),
                        short(total)
                    ),
                );
            }
        }
        ctx.plausible(
            &format!("{p}.body.length_m"),
            u.body.length_m,
            "the body length",
            BODY_LENGTH,
        );
        ctx.plausible(
            &format!("{p}.body.width_m"),
            u.body.width_m,
            "the body width",
            BODY_WIDTH,
        );
        ctx.plausible(
            &format!("{p}.cog_height_m"),
            u.cog_height_m,
            "the CoG height",
            COG_HEIGHT,
        );
        let (m, inertia, len) = (u.mass_kg, u.yaw_inertia_kg_m2, u.body.length_m);
        if m > 0.0 && inertia > 0.0 && len > 0.0 && (m * inertia * len).is_finite() {
            let k = (inertia / m).sqrt();
            let (r, (lo, hi), (ulo, uhi)) = (k / len, GYRATION.possible, GYRATION.usual);
            let said = format!(
                " = {}: the radius of gyration √(I/m) = {} m is {} × the body length ({} m)",
                short(inertia),
                short(k),
                short(r),
                short(len)
            );
            let q = format!("{p}.yaw_inertia_kg_m2");
            if !(lo..=hi).contains(&r) {
                ctx.implausible(
                    &q,
                    format!("{said}; it must lie within {} … {}", short(lo), short(hi)),
                );
            } else if !(ulo..=uhi).contains(&r) {
                ctx.warn(
                    &q,
                    format!(
                        "{said}, which is unusual (usually {} … {})",
                        short(ulo),
                        short(uhi)
                    ),
                );
            }
        }
        for (name, c) in [
            ("front_coupling", &u.front_coupling),
            ("rear_coupling", &u.rear_coupling),
        ] {
            if let Some(c) = c {
                ctx.plausible(
                    &format!("{p}.{name}.height_m"),
                    c.height_m,
                    "the coupling height",
                    COUPLING_HEIGHT,
                );
            }
        }
        for (k, a) in u.axles.iter().enumerate() {
            let p = format!("{p}.axles[{k}]");
            ctx.plausible(
                &format!("{p}.half_track_m"),
                a.half_track_m,
                "the half track",
                HALF_TRACK,
            );
            ctx.plausible(
                &format!("{p}.scrub_radius_m"),
                a.scrub_radius_m,
                "the scrub radius",
                SCRUB_RADIUS,
            );
            if let Some(d) = a.dual_spacing_m {
                ctx.plausible(
                    &format!("{p}.dual_spacing_m"),
                    d,
                    "the twin spacing",
                    DUAL_SPACING,
                );
            }
            ctx.plausible(
                &format!("{p}.roll_stiffness_n_m_per_rad"),
                a.roll_stiffness_n_m_per_rad,
                "the roll stiffness",
                ROLL_STIFFNESS,
            );
            ctx.plausible(
                &format!("{p}.roll_centre_height_m"),
                a.roll_centre_height_m,
                "the roll-centre height",
                ROLL_CENTRE,
            );
            let optional = [
                (
                    "max_brake_torque_n_m",
                    a.max_brake_torque_n_m,
                    "the brake torque",
                    BRAKE_TORQUE,
                ),
                (
                    "steer_wheelbase_m",
                    a.steer_wheelbase_m,
                    "the steering wheelbase",
                    STEER_WHEELBASE,
                ),
                (
                    "command_ratio",
                    a.command_ratio,
                    "the command-steer ratio",
                    COMMAND_RATIO,
                ),
                (
                    "castor_trail_m",
                    a.castor_trail_m,
                    "the castor trail",
                    CASTOR_TRAIL,
                ),
                (
                    "centring_stiffness_n_m_per_rad",
                    a.centring_stiffness_n_m_per_rad,
                    "the centring stiffness",
                    CENTRING,
                ),
                (
                    "steer_damping_n_m_s_per_rad",
                    a.steer_damping_n_m_s_per_rad,
                    "the steering damper",
                    STEER_DAMPING,
                ),
                (
                    "steer_lock_speed_kmh",
                    a.steer_lock_speed_kmh,
                    "the lock speed",
                    LOCK_SPEED,
                ),
                ("load_share", a.load_share, "the load share", LOAD_SHARE),
            ];
            ctx.plausible_optional(&p, &optional);
            let t = a.tyre.spec();
            let p = format!("{p}.tyre");
            ctx.plausible(
                &format!("{p}.friction_coefficient"),
                t.friction_coefficient,
                "the friction coefficient",
                FRICTION,
            );
            let optional = [
                (
                    "cornering_stiffness_n_per_rad",
                    t.cornering_stiffness_n_per_rad,
                    "the cornering stiffness",
                    CORNERING,
                ),
                (
                    "longitudinal_stiffness_n",
                    t.longitudinal_stiffness_n,
                    "the slip stiffness",
                    SLIP_STIFFNESS,
                ),
                (
                    "nominal_load_n",
                    t.nominal_load_n,
                    "the nominal load",
                    NOMINAL_LOAD,
                ),
                (
                    "rolling_radius_m",
                    t.rolling_radius_m,
                    "the rolling radius",
                    ROLLING_RADIUS,
                ),
                ("width_m", t.width_m, "the tyre width", TYRE_WIDTH),
            ];
            ctx.plausible_optional(&p, &optional);
            ctx.plausible(
                &format!("{p}.spin_inertia_kg_m2"),
                t.spin_inertia_kg_m2,
                "the spin inertia",
                SPIN_INERTIA,
            );
            ctx.plausible(
                &format!("{p}.rolling_resistance"),
                t.rolling_resistance,
                "the rolling resistance",
                ROLLING_RESISTANCE,
            );
            for (key, v) in [
                ("relaxation_length_lateral_m", t.relaxation_length_lateral_m),
                (
                    "relaxation_length_longitudinal_m",
                    t.relaxation_length_longitudinal_m,
                ),
            ] {
                if v != 0.0 {
                    ctx.plausible(
                        &format!("{p}.{key}"),
                        v,
                        "the relaxation length (0: none)",
                        RELAXATION,
                    );
                }
            }
        }
    }
}

fn validate_couplings(spec: &VehicleSpec, i: usize, ctx: &mut Checker) {
    let u = &spec.units[i];
    let p = format!("units[{i}]");
    match (&u.front_coupling, i) {
        (Some(_), 0) => ctx.fail(
            &format!("{p}.front_coupling"),
            ": the towing unit (the first) has nothing ahead to couple to".into(),
        ),
        (None, i) if i > 0 => ctx.fail(
            &format!("{p}.front_coupling"),
            format!(
                ": a towed unit needs a front coupling to `{}`",
                spec.units[i - 1].name
            ),
        ),
        (Some(f), _) if f.kind.is_rear_half() => ctx.fail(
            &format!("{p}.front_coupling.kind"),
            format!(
                " = \"{}\": a front coupling is a kingpin, drawbar_eye or rigid_drawbar",
                f.kind.name()
            ),
        ),
        _ => {}
    }
    if let Some(r) = &u.rear_coupling {
        if !r.kind.is_rear_half() {
            ctx.fail(
                &format!("{p}.rear_coupling.kind"),
                format!(
                    " = \"{}\": a rear coupling is a fifth_wheel or hitch",
                    r.kind.name()
                ),
            );
        }
    }
    if let Some(next) = spec.units.get(i + 1) {
        match (&u.rear_coupling, &next.front_coupling) {
            (None, _) => ctx.fail(
                &format!("{p}.rear_coupling"),
                format!(
                    ": `{}` tows `{}` and needs a rear coupling",
                    u.name, next.name
                ),
            ),
            (Some(r), Some(f))
                if r.kind.is_rear_half()
                    && !f.kind.is_rear_half()
                    && !r.kind.mates_with(f.kind) =>
            {
                ctx.fail(
                        &format!("units[{}].front_coupling.kind", i + 1),
                        format!(
                            " = \"{}\": does not mate with the {} at the rear of `{}` (a fifth_wheel takes a kingpin; a hitch takes a drawbar_eye or rigid_drawbar)",
                            f.kind.name(),
                            r.kind.name(),
                            u.name
                        ),
                    );
            }
            _ => {}
        }
    }
}

fn validate_axle(p: &str, a: &AxleSpec, unit: usize, n_units: usize, len: f64, ctx: &mut Checker) {
    ctx.on_body(&format!("{p}.x_m"), a.x_m, len, "axle");
    ctx.positive(
        &format!("{p}.half_track_m"),
        a.half_track_m,
        "the half track",
    );
    ctx.non_negative(
        &format!("{p}.scrub_radius_m"),
        a.scrub_radius_m,
        "the scrub radius",
    );
    match (a.tyres, a.dual_spacing_m) {
        (TyreLayout::Dual, None) => ctx.fail(
            &format!("{p}.tyres"),
            " = \"dual\": dual tyres need dual_spacing_m".into(),
        ),
        (TyreLayout::Dual, Some(s)) => {
            let q = format!("{p}.dual_spacing_m");
            ctx.positive(&q, s, "the twin spacing");
            if s.is_finite()
                && a.half_track_m.is_finite()
                && s / 2.0 >= a.half_track_m + a.scrub_radius_m
            {
                ctx.fail(
                    &q,
                    format!(
                        " = {}: the inner twin tyres would cross the centre line",
                        short(s)
                    ),
                );
            }
        }
        (TyreLayout::Single, Some(s)) => ctx.fail(
            &format!("{p}.dual_spacing_m"),
            format!(
                " = {}: only dual tyres have a twin spacing (set tyres = \"dual\")",
                short(s)
            ),
        ),
        (TyreLayout::Single | TyreLayout::Lumped, None) => {}
        (TyreLayout::Lumped, Some(s)) => ctx.fail(
            &format!("{p}.dual_spacing_m"),
            format!(
                " = {}: a lumped axle has one tyre at its centreline, no twin spacing",
                short(s)
            ),
        ),
    }
    if a.tyres == TyreLayout::Lumped && a.scrub_radius_m != 0.0 {
        ctx.fail(
            &format!("{p}.scrub_radius_m"),
            format!(
                " = {}: a lumped axle's tyre stands on the centreline; it has no scrub radius",
                short(a.scrub_radius_m)
            ),
        );
    }
    match a.steering {
        SteeringKind::Driver if unit > 0 => ctx.fail(
            &format!("{p}.steering"),
            " = \"driver\": the driver steers only the towing unit; a steered axle on a towed unit needs a steering law (steering = \"command\" with command_hinge and command_ratio)".into(),
        ),
        SteeringKind::Command => match (a.command_hinge, a.command_ratio) {
            (Some(h), Some(r)) => {
                if h == 0 || h >= n_units {
                    ctx.fail(
                        &format!("{p}.command_hinge"),
                        format!(" = {h}: hinges are numbered 1 … {} (1 = the first coupling)", n_units - 1),
                    );
                }
                ctx.finite(&format!("{p}.command_ratio"), r);
            }
            _ => ctx.fail(
                &format!("{p}.steering"),
                " = \"command\": a command-steered axle needs its steering law, command_hinge and command_ratio".into(),
            ),
        },
        _ => {}
    }
    if a.steering == SteeringKind::SelfSteering {
        for (key, v) in [
            ("castor_trail_m", a.castor_trail_m),
            ("steer_damping_n_m_s_per_rad", a.steer_damping_n_m_s_per_rad),
            ("steer_lock_deg", a.steer_lock_deg),
            ("steer_lock_speed_kmh", a.steer_lock_speed_kmh),
        ] {
            if let Some(v) = v {
                ctx.positive(&format!("{p}.{key}"), v, "this self-steering parameter");
            }
        }
        if let Some(k) = a.centring_stiffness_n_m_per_rad {
            ctx.non_negative(
                &format!("{p}.centring_stiffness_n_m_per_rad"),
                k,
                "the centring stiffness",
            );
        }
        if let Some(l) = a.steer_lock_deg {
            if l >= 90.0 {
                ctx.fail(
                    &format!("{p}.steer_lock_deg"),
                    format!(" = {}: the steering lock must be below 90°", short(l)),
                );
            }
        }
    } else if a.castor_trail_m.is_some()
        || a.centring_stiffness_n_m_per_rad.is_some()
        || a.steer_damping_n_m_s_per_rad.is_some()
        || a.steer_lock_deg.is_some()
        || a.steer_lock_speed_kmh.is_some()
    {
        ctx.fail(
            &format!("{p}.castor_trail_m"),
            ": castor_trail_m, centring_stiffness_n_m_per_rad, steer_damping_n_m_s_per_rad, steer_lock_deg and steer_lock_speed_kmh apply only to steering = \"self\"".into(),
        );
    }
    if a.steering != SteeringKind::Command
        && (a.command_hinge.is_some() || a.command_ratio.is_some())
    {
        ctx.fail(
            &format!("{p}.command_hinge"),
            ": command_hinge and command_ratio apply only to steering = \"command\"".into(),
        );
    }
    if a.steering != SteeringKind::Driver
        && (a.ackermann.is_some() || a.steer_wheelbase_m.is_some())
    {
        ctx.fail(
            &format!("{p}.ackermann"),
            ": ackermann and steer_wheelbase_m apply only to steering = \"driver\"".into(),
        );
    }
    if let Some(l) = a.steer_wheelbase_m {
        ctx.positive(
            &format!("{p}.steer_wheelbase_m"),
            l,
            "the steering wheelbase",
        );
    }
    match (&a.group, a.load_share) {
        (None, Some(s)) => ctx.fail(
            &format!("{p}.load_share"),
            format!(
                " = {}: load_share applies only to axles in a group",
                short(s)
            ),
        ),
        (_, Some(s)) => ctx.positive(&format!("{p}.load_share"), s, "the load share"),
        _ => {}
    }
    ctx.positive(
        &format!("{p}.roll_stiffness_n_m_per_rad"),
        a.roll_stiffness_n_m_per_rad,
        "the roll stiffness",
    );
    ctx.non_negative(
        &format!("{p}.roll_centre_height_m"),
        a.roll_centre_height_m,
        "the roll-centre height",
    );
    if let Some(t) = a.max_brake_torque_n_m {
        ctx.non_negative(&format!("{p}.max_brake_torque_n_m"), t, "the brake torque");
    }
    if a.abs == Some(true) && !a.braked {
        ctx.fail(
            &format!("{p}.abs"),
            "anti-lock braking needs brakes: the axle has braked = false".into(),
        );
    }
    validate_tyre(&format!("{p}.tyre"), &a.tyre.spec(), ctx);
}

fn validate_tyre(p: &str, t: &TyreSpec, ctx: &mut Checker) {
    let (allowed, model): (&[&str], &str) = match t.model {
        TyreModelKind::Linear => (&["cornering", "longitudinal", "unlimited"], "linear"),
        TyreModelKind::Brush => (&["cornering", "longitudinal", "brush"], "brush"),
        TyreModelKind::MagicFormula => (&["file"], "magic_formula"),
    };
    let given = [
        (
            "cornering",
            "cornering_stiffness_n_per_rad",
            t.cornering_stiffness_n_per_rad.is_some(),
        ),
        (
            "longitudinal",
            "longitudinal_stiffness_n",
            t.longitudinal_stiffness_n.is_some(),
        ),
        ("brush", "nominal_load_n", t.nominal_load_n.is_some()),
        ("brush", "load_exponent", t.load_exponent.is_some()),
        ("file", "file", t.file.is_some()),
        (
            "unlimited",
            "friction",
            t.friction != super::spec::FrictionLimit::Limited,
        ),
    ];
    for (kind, key, present) in given {
        if present && !allowed.contains(&kind) {
            ctx.fail(
                &format!("{p}.{key}"),
                format!(": does not apply to model = \"{model}\""),
            );
        }
    }
    match t.model {
        TyreModelKind::Linear | TyreModelKind::Brush => {
            match t.cornering_stiffness_n_per_rad {
                Some(c) => ctx.positive(
                    &format!("{p}.cornering_stiffness_n_per_rad"),
                    c,
                    "the cornering stiffness",
                ),
                None => ctx.fail(
                    &format!("{p}.cornering_stiffness_n_per_rad"),
                    format!(": missing; model = \"{model}\" needs the cornering stiffness"),
                ),
            }
            if let Some(k) = t.longitudinal_stiffness_n {
                ctx.positive(
                    &format!("{p}.longitudinal_stiffness_n"),
                    k,
                    "the slip stiffness",
                );
            }
            if let Some(f) = t.nominal_load_n {
                ctx.positive(&format!("{p}.nominal_load_n"), f, "the nominal load");
            }
            if let Some(e) = t.load_exponent {
                if ctx.finite(&format!("{p}.load_exponent"), e) && !(0.0..=2.0).contains(&e) {
                    ctx.fail(
                        &format!("{p}.load_exponent"),
                        format!(" = {}: must lie in 0 … 2", short(e)),
                    );
                }
            }
        }
        TyreModelKind::MagicFormula => {
            if t.file.is_none() {
                ctx.fail(
                    &format!("{p}.file"),
                    ": missing; model = \"magic_formula\" needs its .tir file".into(),
                );
            }
        }
    }
    if t.friction_scale.is_some() {
        ctx.fail(
            &format!("{p}.friction_scale"),
            ": was removed, since scaling LMUX and LMUY does not say what friction the tyre realises (a scale of 0.714 on this shape of curve gave a 0.6 road, not 0.8): state the peak friction the tyre realises on the dry road as friction_coefficient (default 0.8), and the road of a run as its friction (--mu, default 0.8)".into(),
        );
    }
    ctx.positive(
        &format!("{p}.friction_coefficient"),
        t.friction_coefficient,
        "the friction coefficient",
    );
    if let Some(r) = t.rolling_radius_m {
        ctx.positive(&format!("{p}.rolling_radius_m"), r, "the rolling radius");
    }
    if let Some(w) = t.width_m {
        ctx.positive(&format!("{p}.width_m"), w, "the tyre width");
    }
    ctx.positive(
        &format!("{p}.spin_inertia_kg_m2"),
        t.spin_inertia_kg_m2,
        "the spin inertia",
    );
    ctx.non_negative(
        &format!("{p}.rolling_resistance"),
        t.rolling_resistance,
        "the rolling resistance",
    );
    ctx.non_negative(
        &format!("{p}.relaxation_length_lateral_m"),
        t.relaxation_length_lateral_m,
        "the relaxation length",
    );
    ctx.non_negative(
        &format!("{p}.relaxation_length_longitudinal_m"),
        t.relaxation_length_longitudinal_m,
        "the relaxation length",
    );
}

/// The tyre model and wheel data of an axle whose tyres carry `static_load` \[N\] each.
/// `parsed` caches Magic Formula files by name (`None`: the file was refused, and said so
/// once).
fn build_tyre(
    p: &str,
    t: &TyreSpec,
    static_load: f64,
    tyres: TyreSource,
    parsed: &mut BTreeMap<String, Option<MagicFormula>>,
    ctx: &mut Checker,
) -> Option<(Tyre, WheelData)> {
    let mut radius = 0.5;
    let mut width = 0.3;
    let tyre = match t.model {
        TyreModelKind::Linear => {
            let c = t.cornering_stiffness_n_per_rad.unwrap_or(0.0);
            Tyre::Linear(LinearTyre {
                cornering_stiffness: c,
                longitudinal_stiffness: t.longitudinal_stiffness_n.unwrap_or(0.95 * c),
                friction_coefficient: t.friction_coefficient,
                friction: match t.friction {
                    super::spec::FrictionLimit::Limited => LinearFriction::Circle,
                    super::spec::FrictionLimit::None => LinearFriction::Unlimited,
                    super::spec::FrictionLimit::LongitudinalFirst => {
                        LinearFriction::LongitudinalFirst
                    }
                },
            })
        }
        TyreModelKind::Brush => {
            let c = t.cornering_stiffness_n_per_rad.unwrap_or(0.0);
            Tyre::Brush(BrushTyre {
                cornering_stiffness: c,
                longitudinal_stiffness: t.longitudinal_stiffness_n.unwrap_or(0.95 * c),
                nominal_load: t.nominal_load_n.unwrap_or(static_load),
                load_exponent: t.load_exponent.unwrap_or(0.8),
                friction_coefficient: t.friction_coefficient,
            })
        }
        TyreModelKind::MagicFormula => {
            let name = t.file.clone().unwrap_or_default();
            if !parsed.contains_key(&name) {
                let read = tyres(&name).and_then(|text| {
                    MagicFormula::from_tir_cached(&text).map_err(|e| e.to_string())
                });
                if let Err(e) = &read {
                    ctx.fail(&format!("{p}.file"), format!(" = \"{name}\": {e}"));
                }
                parsed.insert(name.clone(), read.ok());
            }
            let mut mf = parsed[&name].clone()?;
            // The road's friction as this tyre realises it at its static load (docs/vehicle-
            // format.md, "Road friction"): LMUX and LMUY scaled so both realised peaks equal
            // friction_coefficient. The peaks scale in proportion to LMU (the slip axis
            // stretches), so one scaling suffices; a second corrects the slip-range ends.
            let target = t.friction_coefficient;
            // The file's own surface, at its nominal load (a point of the file's table of
            // realised peaks), against the road it is to realise.
            let (own_x, own_y) = mf.peak_friction_xy(mf.c.FNOMIN);
            let off = |mu: f64| (mu / target - 1.0).abs() > 0.1;
            if off(own_x) || off(own_y) {
                ctx.warn(
                    &format!("{p}.file"),
                    format!(
                        " = \"{name}\": the file's own tyre realises μ_x {:.3}, μ_y {:.3} at its FNOMIN {:.0} N, more than 10 % from the {} the tyre is to realise (friction_coefficient): its grip is scaled to it",
                        own_x, own_y, mf.c.FNOMIN, short(target)
                    ),
                );
            }
            // First from the table (within 0.5 %), then corrected by one scan of the curves at
            // the static load (the peaks scale in proportion to LMU: exact but for the slip
            // range's ends).
            let (tx, ty) = mf.peak_friction_xy(static_load);
            if tx > 0.0 && ty > 0.0 {
                mf.scale_friction(target / tx, target / ty);
            }
            let real = curve::realised(&mf, static_load, 1.0);
            if real.peak_mu_x > 0.0 && real.peak_mu_y > 0.0 {
                mf.scale_friction(target / real.peak_mu_x, target / real.peak_mu_y);
            }
            radius = mf.default_rolling_radius();
            if mf.c.WIDTH > 0.0 {
                width = mf.c.WIDTH;
            }
            Tyre::MagicFormula(Box::new(mf))
        }
    };
    Some((
        tyre,
        WheelData {
            rolling_radius: t.rolling_radius_m.unwrap_or(radius),
            width: t.width_m.unwrap_or(width),
            spin_inertia: t.spin_inertia_kg_m2,
            rolling_resistance: t.rolling_resistance,
            relaxation_lateral: t.relaxation_length_lateral_m,
            relaxation_longitudinal: t.relaxation_length_longitudinal_m,
        },
    ))
}

/// Builds the simulation form from a validated spec (stations relative to each CoG).
fn build(spec: VehicleSpec, tyres: TyreSource, ctx: &mut Checker) -> Result<Combination, ()> {
    let coupling = |c: &Option<CouplingSpec>, cog: f64| {
        c.map(|c| Coupling {
            kind: c.kind,
            x: cog - c.x_m,
            height: c.height_m,
        })
    };
    // Per unit, the file indices of its axles from front to rear.
    let orders: Vec<Vec<usize>> = spec
        .units
        .iter()
        .map(|u| {
            let mut order: Vec<usize> = (0..u.axles.len()).collect();
            order.sort_by(|&a, &b| u.axles[a].x_m.total_cmp(&u.axles[b].x_m));
            order
        })
        .collect();
    let mut units: Vec<Unit> = Vec::with_capacity(spec.units.len());
    let mut statics = Vec::with_capacity(spec.units.len());
    for (u, order) in spec.units.iter().zip(&orders) {
        let cog = u.cog_x_m;
        let mut group_names: Vec<&str> = Vec::new();
        let mut axles = Vec::with_capacity(u.axles.len());
        let mut support = Vec::with_capacity(u.axles.len());
        for &k in order {
            let a = &u.axles[k];
            let id = match &a.group {
                Some(g) => match group_names.iter().position(|n| n == g) {
                    Some(p) => p,
                    None => {
                        group_names.push(g);
                        group_names.len() - 1
                    }
                },
                None => {
                    group_names.push("");
                    group_names.len() - 1
                }
            };
            support.push((cog - a.x_m, id, a.load_share.unwrap_or(1.0)));
            axles.push(Axle {
                x: cog - a.x_m,
                half_track: a.half_track_m,
                layout: a.tyres,
                dual_spacing: a.dual_spacing_m.unwrap_or(0.0),
                steering: Steering::Fixed,
                scrub_radius: a.scrub_radius_m,
                driven: a.driven,
                braked: a.braked,
                abs: a.abs.unwrap_or(a.braked),
                support_group: id,
                load_share: a.load_share.unwrap_or(1.0),
                differential: a.differential,
                max_brake_torque: a.max_brake_torque_n_m.unwrap_or(f64::INFINITY),
                roll_stiffness: a.roll_stiffness_n_m_per_rad,
                roll_centre_height: a.roll_centre_height_m,
                // Set once the static loads are known (a brush tyre's default nominal load).
                tyre: Tyre::Linear(LinearTyre {
                    cornering_stiffness: 0.0,
                    longitudinal_stiffness: 0.0,
                    friction_coefficient: 0.0,
                    friction: LinearFriction::Circle,
                }),
                wheel: WheelData {
                    rolling_radius: 0.5,
                    width: 0.3,
                    spin_inertia: 1.0,
                    rolling_resistance: 0.0,
                    relaxation_lateral: 0.0,
                    relaxation_longitudinal: 0.0,
                },
                static_load: 0.0,
            });
        }
        let front = coupling(&u.front_coupling, cog);
        let rear = coupling(&u.rear_coupling, cog);
        statics.push(UnitStatics {
            mass: u.mass_kg,
            front_support: front
                .filter(|c| c.kind.carries_vertical_load())
                .map(|c| c.x),
            rear_coupling: rear.map(|c| c.x),
            axles: support,
        });
        units.push(Unit {
            name: u.name.clone(),
            mass: u.mass_kg,
            yaw_inertia: u.yaw_inertia_kg_m2,
            cog_height: u.cog_height_m,
            body: Body {
                front: cog,
                rear: cog - u.body.length_m,
                half_width: u.body.width_m / 2.0,
            },
            front_coupling: front,
            rear_coupling: rear,
            axles,
            aero: u.aero.map(|a| Aero {
                coefficient: 0.5 * a.air_density_kg_m3 * a.drag_area_m2,
                x: cog - a.x_m,
            }),
        });
    }
    let loads = match static_loads(&statics) {
        Ok(l) => l,
        Err(e) => {
            ctx.fail(
                &format!("units[{}].axles", e.unit),
                format!(": {}", e.message),
            );
            return Err(());
        }
    };
    // Loads given directly need not balance the weights (a peer's identified values): say so.
    let given: f64 = spec
        .units
        .iter()
        .flat_map(|u| &u.axles)
        .filter_map(|a| a.static_load_n)
        .sum();
    let weight: f64 = spec.units.iter().map(|u| u.mass_kg).sum::<f64>() * GRAVITY;
    if given > 0.0 && (given / weight - 1.0).abs() > 0.005 {
        ctx.warn(
            "units",
            format!(
                ": the given static axle loads sum to {:.2} kN, the weights to {:.2} kN ({:+.1} %); the tyres carry the given loads",
                given / 1e3,
                weight / 1e3,
                100.0 * (given / weight - 1.0)
            ),
        );
    }
    // Tyres and steering laws need the static loads (brush nominal load, Ackermann wheelbase).
    let mut parsed = BTreeMap::new();
    let mut tyre_failed = false;
    let mut self_steering = 0;
    for (i, (u, order)) in spec.units.iter().zip(&orders).enumerate() {
        let unit = &mut units[i];
        for (slot, &k) in order.iter().enumerate() {
            let axle = &mut unit.axles[slot];
            axle.static_load = u.axles[k]
                .static_load_n
                .unwrap_or(loads.axle_loads[i][slot]);
            let per_tyre = axle.static_load
                / match axle.layout {
                    TyreLayout::Dual => 4.0,
                    TyreLayout::Single => 2.0,
                    TyreLayout::Lumped => 1.0,
                };
            let path = format!("units[{i}].axles[{k}].tyre");
            match build_tyre(
                &path,
                &u.axles[k].tyre.spec(),
                per_tyre,
                tyres,
                &mut parsed,
                ctx,
            ) {
                Some((t, w)) => {
                    axle.tyre = t;
                    axle.wheel = w;
                }
                None => tyre_failed = true,
            }
        }
        // Load-weighted centre of the fixed axles: the default Ackermann reference.
        let (sum_w, sum_wx) = order
            .iter()
            .zip(&unit.axles)
            .filter(|(&k, _)| u.axles[k].steering == SteeringKind::Fixed)
            .fold((0.0, 0.0), |(w, wx), (_, a)| {
                (w + a.static_load, wx + a.static_load * a.x)
            });
        for (slot, &k) in order.iter().enumerate() {
            let a = &u.axles[k];
            unit.axles[slot].steering = match a.steering {
                SteeringKind::Fixed => Steering::Fixed,
                SteeringKind::Command => Steering::Command {
                    hinge: a.command_hinge.unwrap_or(1),
                    ratio: a.command_ratio.unwrap_or(0.0),
                },
                SteeringKind::SelfSteering => {
                    self_steering += 1;
                    Steering::SelfSteering(SelfSteering {
                        index: self_steering - 1,
                        trail: a.castor_trail_m.unwrap_or(0.15),
                        stiffness: a.centring_stiffness_n_m_per_rad.unwrap_or(2.0e4),
                        damping: a.steer_damping_n_m_s_per_rad.unwrap_or(5.0e3),
                        lock: a.steer_lock_deg.unwrap_or(20.0).to_radians(),
                        lock_speed: a.steer_lock_speed_kmh.map_or(f64::INFINITY, |v| v / 3.6),
                    })
                }
                SteeringKind::Driver if !a.ackermann.unwrap_or(true) => Steering::Driver {
                    ackermann_wheelbase: None,
                },
                SteeringKind::Driver => {
                    let l = match a.steer_wheelbase_m {
                        Some(l) => l,
                        None if sum_w > 0.0 => unit.axles[slot].x - sum_wx / sum_w,
                        None => {
                            ctx.fail(
                                &format!("units[{i}].axles[{k}].ackermann"),
                                ": Ackermann steering needs steer_wheelbase_m when the unit has no fixed axle".into(),
                            );
                            return Err(());
                        }
                    };
                    if l <= 0.0 {
                        ctx.fail(
                            &format!("units[{i}].axles[{k}].steer_wheelbase_m"),
                            format!(" = {}: the Ackermann wheelbase must be positive (the steered axle must lie ahead of the fixed axles)", short(l)),
                        );
                        return Err(());
                    }
                    Steering::Driver {
                        ackermann_wheelbase: Some(l),
                    }
                }
            };
        }
    }
    if tyre_failed {
        return Err(());
    }
    let wheels = wheels_of(&units);
    let load_model = spec.loads.map(load_model_of);
    let speed_law = spec.speed_control.map(|s| SpeedLaw {
        kp: s.kp_1_s.unwrap_or(2.0),
        ki: match s.law {
            SpeedLawKind::Pi => s.ki_1_s2.unwrap_or(1.0),
            SpeedLawKind::P => 0.0,
        },
        max_acceleration: s.max_acceleration_m_s2.unwrap_or(2.0),
        max_force: s.max_force_n,
        negative_drive: s.negative_drive,
    });
    let spec_powertrain = spec.powertrain.as_ref().map(Powertrain::of);
    let combination = Combination {
        name: spec.name.clone(),
        description: spec.description.clone(),
        units,
        wheels,
        spec,
        load_model,
        speed_law,
        powertrain: spec_powertrain,
        warnings: Vec::new(),
    };
    if let Err(e) = LoadTransfer::new(&combination) {
        ctx.fail(
            &format!("units[{}].axles", e.unit),
            format!(": {}", e.message),
        );
        return Err(());
    }
    Ok(combination)
}

/// Tyre positions of all units, as mirror pairs (outer pair first), with static loads.
fn wheels_of(units: &[Unit]) -> Vec<Wheel> {
    let mut wheels = Vec::new();
    for (i, u) in units.iter().enumerate() {
        for (k, a) in u.axles.iter().enumerate() {
            let per_side = match a.layout {
                TyreLayout::Single | TyreLayout::Lumped => 1,
                TyreLayout::Dual => 2,
            };
            let load = a.static_load / (2 * per_side) as f64;
            let tyres: &[(&str, f64)] = match a.layout {
                TyreLayout::Single | TyreLayout::Lumped => &[("", 0.0)],
                TyreLayout::Dual => &[("o", 0.5), ("i", -0.5)],
            };
            // A lumped axle's tyre: two halves on the centreline (the mirror pair every sum
            // over wheels expects), each carrying half of its load and force.
            let (half_track, share) = match a.layout {
                TyreLayout::Lumped => (0.0, 0.5),
                _ => (a.half_track, 1.0),
            };
            for &(tag, twin) in tyres {
                for side in [Side::Left, Side::Right] {
                    let s = side.sign();
                    let letter = if side == Side::Left { "l" } else { "r" };
                    wheels.push(Wheel {
                        name: format!("{}_a{}_{letter}{tag}", u.name, k + 1),
                        unit: i,
                        axle: k,
                        side,
                        pivot: [a.x, s * half_track],
                        lateral_offset: s * (a.scrub_radius + twin * a.dual_spacing),
                        static_load: load,
                        share,
                    });
                }
            }
        }
    }
    wheels
}
