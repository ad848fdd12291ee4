//! Static rollover threshold (docs/measures.md; NTC PBS 2008 SRT), from the quasi-static
//! roll model of `loads.rs`.
//!
//! In a steady turn every axle's lateral force is its static load × a_y/g and a coupling's
//! lateral force its vertical load × a_y/g (docs/validation.md, closed form C3), so each axle's side transfer
//! Δ_k grows linearly with a_y: Δ_k = a_y Δ'_k. The inner wheels of axle k lift at
//! a_k = (N_k/2)/Δ'_k. SRT is the a_y at which every axle of the rearmost roll-coupled unit
//! (except a steer axle) has lifted: the largest a_k among them. The model stays linear up
//! to there: axles that lift earlier keep their linear share (no redistribution after lift-off),
//! which makes this an estimate of the rigid-suspension kind, documented as such.

use crate::chain::MAX_UNITS;
use crate::loads::{static_loads, LoadTransfer, UnitForces, UnitStatics, GRAVITY};
use crate::vehicle::{Combination, Steering};

/// SRT \[m/s²\] and the index of the first unit of the rearmost roll-coupled group.
pub fn static_rollover_threshold(c: &Combination) -> Option<(f64, usize)> {
    let transfer = LoadTransfer::new(c).ok()?;
    let statics: Vec<UnitStatics> = c.units.iter().map(UnitStatics::of).collect();
    let couplings = static_loads(&statics).ok()?.coupling_loads;
    let n = c.n_units();
    // Unit forces per 1 m/s²: a_y = 1 everywhere, coupling lateral forces from the vertical
    // coupling loads (a towed unit is pulled towards the turn centre at its front coupling).
    let mut units = [UnitForces::default(); MAX_UNITS];
    for i in 0..n {
        let front = couplings[i] / GRAVITY;
        let rear = if i + 1 < n {
            -couplings[i + 1] / GRAVITY
        } else {
            0.0
        };
        units[i] = UnitForces {
            acceleration: [0.0, 1.0],
            front_coupling: [0.0, front],
            rear_coupling: [0.0, rear],
        };
    }
    let na = transfer.n_axles();
    let axle_fy: Vec<f64> = (0..na).map(|k| transfer.static_load(k) / GRAVITY).collect();
    let (mut load, mut delta) = (vec![0.0; na], vec![0.0; na]);
    let mut roll = [0.0; MAX_UNITS];
    transfer.quasi_static(
        &units[..n],
        &[1.0; MAX_UNITS][..n],
        &axle_fy,
        &mut load,
        &mut delta,
        &mut roll,
    );
    let group = transfer.axle_group(na - 1);
    let first_unit = (0..n)
        .find(|&i| {
            let k = c.units[..i].iter().map(|u| u.axles.len()).sum::<usize>();
            !c.units[i].axles.is_empty() && transfer.axle_group(k) == group
        })
        .unwrap_or(n - 1);
    let (mut half_load, mut rate) = (0.0, 0.0);
    let mut k = 0;
    for (i, u) in c.units.iter().enumerate() {
        for a in &u.axles {
            if i >= first_unit
                && transfer.axle_group(k) == group
                && !matches!(a.steering, Steering::Driver { .. })
            {
                half_load += 0.5 * transfer.static_load(k);
                rate += delta[k];
            }
            k += 1;
        }
    }
    let srt = (rate > 0.0).then(|| half_load / rate);
    srt.map(|s| (s, first_unit))
}

/// Height of the combined centre of mass of the roll group whose first unit is `first` (the
/// group runs to the last unit) \[m\].
pub fn group_cog_height(c: &Combination, first: usize) -> f64 {
    let units = &c.units[first..];
    let m: f64 = units.iter().map(|u| u.mass).sum();
    units.iter().map(|u| u.mass * u.cog_height).sum::<f64>() / m
}

/// The rigid-vehicle rollover bound T/(2h) of the roll group whose first unit is `first`:
/// the widest half track of its axles over [`group_cog_height`] \[g\]. A rigid body on its
/// widest track rolls over no later.
pub fn rigid_srt_bound(c: &Combination, first: usize) -> Option<f64> {
    let t = c.units[first..]
        .iter()
        .flat_map(|u| u.axles.iter().map(|a| a.half_track))
        .fold(0.0f64, f64::max);
    let h = group_cog_height(c, first);
    (t > 0.0 && h > 0.0).then(|| t / h)
}

/// The ramp-steer SRT's result: the slowly increasing steady turn of the PBS rules, on the
/// dynamic roll model.
#[derive(Debug, Clone, PartialEq)]
pub struct RampSteer {
    /// The rearmost roll-coupled group's lateral acceleration at rollover \[g\]; `None` when
    /// the run ended without one (then `outcome` says why).
    pub srt_g: Option<f64>,
    /// The greatest lateral acceleration the group reached while the speed still rose (up
    /// to the run's top speed: past it the run is no longer the ramp) \[g\].
    pub reached_g: f64,
    /// When the run ended \[s\], and how (the stop reason).
    pub time: f64,
    /// The stop reason, in words.
    pub outcome: String,
}

/// Rate of the speed ramp that the ramp-steer SRT uses by default \[m/s²\]: on the EMS the
/// lateral acceleration at rollover moves by 0.07 % from 0.1 to 0.05 m/s² and by 0.15 % from
/// 0.05 to 0.025 (docs/validation.md).
pub const RAMP_STEER_RATE: f64 = 0.05;

/// The ramp-steer SRT (NTC PBS 2008 accepts "a slowly increasing steady turn"): the
/// `steady-circle` manoeuvre (the steer axle on R = 100 m, the speed rising at `rate`
/// m/s² until v²/R = 7 m/s²) on the dynamic roll model, with every driven axle's
/// differential locked for the test when `lock` (the default test condition: with open
/// differentials the inner drive wheel spins as it unloads, near 0.36 g on a single drive
/// axle, the speed ramp stalls, and the a_y at rollover does not settle as the ramp slows). SRT is the lateral acceleration of the rearmost roll-coupled group
/// (mass-weighted over its units' centres of mass, each in its own frame) when the rollover
/// event ends the run. Any other end (the drive wheels spin, the steer axle lifts and the
/// driver loses the circle, a group ahead rolls first) gives no SRT, only how far the run
/// came.
pub fn ramp_steer_srt(c: &Combination, rate: f64, lock: bool) -> Result<RampSteer, String> {
    let mut c = c.clone();
    for a in c.units.iter_mut().flat_map(|u| u.axles.iter_mut()) {
        if a.driven && lock {
            a.differential = crate::vehicle::spec::Differential::Locked;
        }
    }
    let m = crate::manoeuvre::find("steady-circle").expect("catalogued");
    let sets = [
        ("ay_max_m_s2".to_string(), 7.0),
        ("rate_m_s2".to_string(), rate),
    ];
    let values = m.values(&sets).map_err(|e| e.to_string())?;
    let mut run = m.prepare(&c, &values).map_err(|e| e.to_string())?;
    run.settings.roll = Some(crate::vehicle::spec::RollModel::Dynamic);
    let t = crate::sim::simulate(&c, &run.inputs, &run.settings);
    let roll = crate::roll::DynamicRoll::new(&c);
    let last = roll.group_of(roll.body_of(c.n_units() - 1));
    let group: Vec<usize> = (0..c.n_units())
        .filter(|&i| roll.group_of(roll.body_of(i)) == last)
        .collect();
    let mass: f64 = group.iter().map(|&i| c.units[i].mass).sum();
    let columns: Vec<&[f64]> = group
        .iter()
        .map(|&i| t.get(&format!("unit{i}_ay_m_s2")))
        .collect();
    let ay = |s: usize| {
        group
            .iter()
            .zip(&columns)
            .map(|(&i, col)| c.units[i].mass * col[s])
            .sum::<f64>()
            .abs()
            / (mass * GRAVITY)
    };
    let vx = t.get("unit0_vx_m_s");
    let top = (0..t.samples).fold(0, |b, s| if vx[s] > vx[b] { s } else { b });
    let reached_g = (0..=top).map(ay).fold(0.0, f64::max);
    // The rearmost group's rollover; a group ahead that rolls first ends the test unmeasured.
    let names = group
        .iter()
        .map(|&i| c.units[i].name.as_str())
        .collect::<Vec<_>>()
        .join(" + ");
    let srt_g = match &t.stop {
        crate::trajectory::StopReason::Rollover { detail }
            if detail.contains(&format!("of {names} ")) =>
        {
            Some(ay(t.samples - 1))
        }
        _ => None,
    };
    Ok(RampSteer {
        srt_g,
        reached_g,
        time: t.stop_time,
        outcome: t.stop.to_string(),
    })
}
