//! The linear model ẋ = A x + B δ, y = C x + D δ about the steady state.

use super::equilibrium::*;
use super::jacobian::*;
use super::*;
use crate::sim::Model;
use crate::vehicle::Combination;

/// The linear model about the steady state at `point`, with the exact Jacobian.
pub fn linearise(c: &Combination, point: OperatingPoint) -> Result<Linearisation, StabilityError> {
    let y = equilibrium(c, point)?;
    let probe: Model = model(c, point);
    let kept = kept_states(&probe);
    let mut ev = Exact::new(c, point, &kept);
    let (_, responses) = ev.eval(&y, point.steer);
    let abcd = ev.jacobian(&y, point.steer);
    Ok(assemble(&probe, point, y, responses, kept, abcd))
}

/// [`linearise`] with the Jacobian by Richardson-extrapolated central differences, every
/// step (`state_scales`) multiplied by `factor`: the cross-check of the exact one.
pub fn linearise_by_differences(
    c: &Combination,
    point: OperatingPoint,
    factor: f64,
) -> Result<Linearisation, StabilityError> {
    let y = equilibrium(c, point)?;
    let mut probe: Model = model(c, point);
    let kept = kept_states(&probe);
    let steps: Vec<f64> = state_scales(&probe, &y, &kept, point.speed)
        .iter()
        .map(|h| h * factor)
        .collect();
    let mut ev = Differences::new(&mut probe, &kept);
    let (_, responses) = ev.eval(&y, point.steer);
    let abcd = ev.jacobian(&y, point.steer, &steps, true);
    Ok(assemble(&probe, point, y, responses, kept, abcd))
}

pub(super) fn assemble(
    model: &Model,
    point: OperatingPoint,
    y: Vec<f64>,
    responses: Vec<f64>,
    kept: Vec<usize>,
    (a, b, c, d): Abcd,
) -> Linearisation {
    let kinds_all = model.state_kinds();
    Linearisation {
        point,
        equilibrium: y,
        equilibrium_responses: responses,
        kinds: kept.iter().map(|&i| kinds_all[i]).collect(),
        states: kept,
        a,
        b,
        c,
        d,
        outputs: model.response_names(),
        n_units: model.n_units(),
    }
}
