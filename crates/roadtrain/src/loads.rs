//! Normal loads. For now the static distribution through the chain; the dynamic transfer
//! (longitudinal and lateral, roll) arrives with the force-model issue.
//!
//! Statics of the chain, solved from the last unit forward: each unit carries its own weight
//! and the vertical load of the coupling behind it (a kingpin or rigid drawbar rests on the
//! unit ahead; a hinged drawbar eye carries nothing). Its supports are its axles and, where
//! the front coupling carries load, the unit ahead. Axles that share a `group` act as one
//! support at the share-weighted centre of the group and split the group's load in proportion
//! to `load_share` (an equalising suspension). The vertical force and pitch-moment balance
//! then determine two supports; a unit with more is statically indeterminate and must group
//! its axles, and a unit with one support must have it under its load centre.

/// Standard gravity used throughout \[m/s²\] (the value of the equation-of-motion fixtures).
pub const GRAVITY: f64 = 9.81;

/// Static-load view of one unit, stations relative to its centre of gravity, forward positive.
#[derive(Debug, Clone)]
pub struct UnitStatics {
    /// Mass \[kg\].
    pub mass: f64,
    /// Station of a front coupling that rests on the unit ahead, if any \[m\].
    pub front_support: Option<f64>,
    /// Station of the rear coupling \[m\] (where the next unit's load, if any, acts).
    pub rear_coupling: Option<f64>,
    /// Axles: station \[m\], support group id (axles with equal ids share), share weight.
    pub axles: Vec<(f64, usize, f64)>,
}

/// Result of the static solution.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticLoads {
    /// Per unit, per axle: vertical load \[N\].
    pub axle_loads: Vec<Vec<f64>>,
    /// Per unit: vertical load its front coupling puts on the unit ahead \[N\] (0 for none).
    pub coupling_loads: Vec<f64>,
}

/// Why a unit's statics cannot be solved.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticsError {
    /// Unit index.
    pub unit: usize,
    /// What is wrong.
    pub message: String,
}

/// Solves the statics of the chain (see the module documentation).
pub fn static_loads(units: &[UnitStatics]) -> Result<StaticLoads, StaticsError> {
    let n = units.len();
    let mut axle_loads = vec![Vec::new(); n];
    let mut coupling_loads = vec![0.0; n];
    let mut load_from_behind = 0.0;
    for i in (0..n).rev() {
        let u = &units[i];
        let weight = u.mass * GRAVITY;
        let rear_x = u.rear_coupling.unwrap_or(0.0);
        // Downward loads and their moment about the centre of gravity (x forward, sum F·x).
        let total = weight + load_from_behind;
        let moment = load_from_behind * rear_x;

        // Supports: groups of axles, then the front coupling.
        let mut groups: Vec<(usize, f64, f64)> = Vec::new(); // (id, Σ share, Σ share·x)
        for &(x, id, share) in &u.axles {
            match groups.iter_mut().find(|g| g.0 == id) {
                Some(g) => {
                    g.1 += share;
                    g.2 += share * x;
                }
                None => groups.push((id, share, share * x)),
            }
        }
        let mut support_x: Vec<f64> = groups.iter().map(|g| g.2 / g.1).collect();
        if let Some(xf) = u.front_support {
            support_x.push(xf);
        }
        let reactions = match support_x.len() {
            1 => {
                let centre = moment / total;
                if (support_x[0] - centre).abs() > 1e-3 {
                    return Err(StaticsError {
                        unit: i,
                        message: format!(
                            "the unit rests on one support at {:.3} m from its centre of gravity but its load centre is at {:.3} m: it cannot stand (give it a load-carrying front coupling, or put the centre of gravity over the axles)",
                            support_x[0], centre
                        ),
                    });
                }
                vec![total]
            }
            2 => {
                let (x1, x2) = (support_x[0], support_x[1]);
                if (x1 - x2).abs() < 1e-6 {
                    return Err(StaticsError {
                        unit: i,
                        message: "the unit's two supports coincide: its statics are undetermined"
                            .to_string(),
                    });
                }
                // R1 + R2 = total, R1 x1 + R2 x2 = moment.
                let r2 = (moment - total * x1) / (x2 - x1);
                vec![total - r2, r2]
            }
            k => {
                return Err(StaticsError {
                    unit: i,
                    message: format!(
                        "the unit has {k} separate supports and is statically indeterminate: give the axles of a tandem or tridem the same `group`"
                    ),
                })
            }
        };
        if let Some(bad) = reactions.iter().find(|&&r| r <= 0.0) {
            return Err(StaticsError {
                unit: i,
                message: format!(
                    "a support of the unit would carry {bad:.0} N (it must push up): the centre of gravity lies outside its supports"
                ),
            });
        }
        axle_loads[i] = u
            .axles
            .iter()
            .map(|&(_, id, share)| {
                let g = groups.iter().position(|g| g.0 == id).expect("group exists");
                reactions[g] * share / groups[g].1
            })
            .collect();
        coupling_loads[i] = if u.front_support.is_some() {
            reactions[reactions.len() - 1]
        } else {
            0.0
        };
        load_from_behind = coupling_loads[i];
    }
    Ok(StaticLoads {
        axle_loads,
        coupling_loads,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tractor–semitrailer: kingpin load carried by the tractor; totals and moments balance.
    #[test]
    fn tractor_semitrailer_balances() {
        let units = vec![
            UnitStatics {
                mass: 8000.0,
                front_support: None,
                rear_coupling: Some(-2.0),
                axles: vec![(1.5, 0, 1.0), (-2.3, 1, 1.0)],
            },
            UnitStatics {
                mass: 30000.0,
                front_support: Some(6.0),
                rear_coupling: None,
                axles: vec![(-1.31, 0, 1.0), (-2.62, 0, 1.0), (-3.93, 0, 1.0)],
            },
        ];
        let s = static_loads(&units).unwrap();
        let kingpin = s.coupling_loads[1];
        let trailer: f64 = s.axle_loads[1].iter().sum();
        assert!((trailer + kingpin - 30000.0 * GRAVITY).abs() < 1e-6);
        // Trailer moment about its CoG vanishes.
        let m: f64 = s.axle_loads[1]
            .iter()
            .zip([-1.31, -2.62, -3.93])
            .map(|(f, x)| f * x)
            .sum::<f64>()
            + kingpin * 6.0;
        assert!(m.abs() < 1e-6);
        let tractor: f64 = s.axle_loads[0].iter().sum();
        assert!((tractor - 8000.0 * GRAVITY - kingpin).abs() < 1e-6);
        let mt = s.axle_loads[0][0] * 1.5 - s.axle_loads[0][1] * 2.3 + kingpin * 2.0;
        assert!(mt.abs() < 1e-6);
        // Equal shares in the tridem.
        assert_eq!(s.axle_loads[1][0], s.axle_loads[1][2]);
    }

    #[test]
    fn three_supports_are_indeterminate() {
        let units = vec![UnitStatics {
            mass: 1.0,
            front_support: None,
            rear_coupling: None,
            axles: vec![(1.0, 0, 1.0), (0.0, 1, 1.0), (-1.0, 2, 1.0)],
        }];
        let e = static_loads(&units).unwrap_err();
        assert!(
            e.message.contains("statically indeterminate"),
            "{}",
            e.message
        );
    }
}
