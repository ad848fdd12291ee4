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
