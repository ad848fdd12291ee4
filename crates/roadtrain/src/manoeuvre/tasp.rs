//! Tracking ability on a straight path (NTC PBS 2008, TASP; docs/standards.md): straight
//! running at speed on a cross-sloped, rough road.

use std::sync::{Arc, OnceLock};

use super::{following, positive, settings, End, Manoeuvre, ManoeuvreError, Param, Run, Values};
use crate::driver::{Path, ReferencePoint};
use crate::roughness::TwoTrack;
use crate::vehicle::spec::RollModel;
use crate::vehicle::Combination;

/// The shipped test road's text: ISO 8608 class C, seed 1, 2 km at 0.5 m
/// (`presets/roads/`; docs/standards.md says why it stands in for the standard's profile).
pub const TASP_ROAD_CSV: &str =
    include_str!("../../../../presets/roads/iso8608-class-c-seed-1.csv");

/// The shipped test road, read once.
pub fn tasp_road() -> Arc<TwoTrack> {
    static ROAD: OnceLock<Arc<TwoTrack>> = OnceLock::new();
    ROAD.get_or_init(|| {
        Arc::new(
            TwoTrack::from_csv(TASP_ROAD_CSV, "presets/roads/iso8608-class-c-seed-1.csv")
                .expect("the shipped road reads"),
        )
    })
    .clone()
}

/// PBS TASP: the steer axle follows a straight line at 100 km/h on a road of 3 % cross-slope
/// whose two wheel tracks are rough.
pub const TASP: Manoeuvre = Manoeuvre {
    name: "tasp",
    summary: "PBS tracking ability on a straight path: the steer-axle centre follows a straight line at 100 km/h (90 km/h for level 4) on a road falling 3 % to the right whose wheel tracks are the shipped ISO 8608 class C profile (or --road-profile); the total swept width over the test length (TASP)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 100.0, doc: "speed (PBS: 100 km/h, 90 km/h for level 4)" },
        Param { key: "cross_slope_pct", unit: "%", default: 3.0, doc: "road cross-slope, falling to the right of the direction of travel positive (PBS: 3 %)" },
        Param { key: "lead_m", unit: "m", default: 200.0, doc: "rough road before the test length, where the steady crabbing on the cross-slope builds up (not measured)" },
        Param { key: "length_m", unit: "m", default: 1000.0, doc: "test length over which the swept width is measured, from the end of the lead" },
        Param { key: "driver_gain_per_s", unit: "1/s", default: 1.0, doc: "the driver's lateral-error gain k_e (its integral gain 0.3 k_e² s⁻¹ keeps the loop's damping): 1, the house driver's, holds the steer axle within about 20 mm of the line; a lower gain lets it wander and widens the swept width" },
    ],
    end: End::EndTime,
    build: tasp,
};

fn tasp(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let length = positive(name, v, "length_m")?;
    let lead = v.get("lead_m").max(0.0);
    // The steer axle runs a little past the end of the test length (the speed controller's
    // lag must not cut the window short); the path goes on beyond it.
    let distance = lead + length + RUN_ON;
    let path = Path::builder(0.0, 0.0, 0.0)
        .straight(distance + 100.0)
        .build();
    let mut inputs = following(c, name, path, ReferencePoint::SteerAxleCentre, speed)?;
    let gain = positive(name, v, "driver_gain_per_s")?;
    if let Some(d) = inputs.driver.as_mut() {
        d.lateral_gain = gain;
        d.integral_gain = 0.3 * gain * gain;
    }
    let road = tasp_road();
    let (_, end) = road.extent();
    if distance > end {
        return Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!(
                "lead_m + length_m = {:.0} m: the road profile ends at {end:.0} m, {RUN_ON:.0} m short of what the run needs",
                lead + length
            ),
        });
    }
    inputs.road.roughness = Some(road);
    let mut settings = settings(distance / speed, v);
    // The test is about suspension travel: on the dynamic roll model wherever the file gives
    // its data.
    if crate::tilt::has_roll_data(c) {
        settings.roll = Some(RollModel::Dynamic);
    }
    Ok(Run {
        inputs,
        settings,
        prescribed: None,
    })
}

/// How far the steer axle runs past the test length's end \[m\].
const RUN_ON: f64 = 5.0;

/// The test window of TASP with parameter values `v`: the steer-axle stations from the end
/// of the lead to the end of the test length \[m\].
pub fn tasp_window(v: &Values) -> (f64, f64) {
    let lead = v.get("lead_m").max(0.0);
    (lead, lead + v.get("length_m"))
}
