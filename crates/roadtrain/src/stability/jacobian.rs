//! The model held at an operating point, the states the linear model keeps and their scales,
//! and its Jacobian: exact in dual numbers, or by central differences as a cross-check.

use nalgebra::{DMatrix, DVector};

use super::*;
use crate::driver::{SpeedControl, SteerInput};
use crate::scalar::{parts, variable, Dual, Scalar};
use crate::sim::{Inputs, Model, Settings, StateKind};
use crate::vehicle::Combination;

/// The model held at `point.speed` with the constant steer `point.steer`, default settings.
pub fn model<T: Scalar>(c: &Combination, point: OperatingPoint) -> Model<T> {
    let inputs = Inputs::new(
        SteerInput::Constant { angle: point.steer },
        SpeedControl::Hold {
            target: point.speed,
        },
        point.speed,
    );
    Model::new(c, &inputs, &Settings::new(1.0))
}

/// The states x of the linear model: all but the ignorable position and heading and the
/// states these settings never change.
pub(super) fn kept_states<T: Scalar>(model: &Model<T>) -> Vec<usize> {
    let frozen = model.frozen_states();
    model
        .state_kinds()
        .iter()
        .enumerate()
        .filter(|(i, k)| !frozen[*i] && !matches!(k, StateKind::Position | StateKind::Heading))
        .map(|(i, _)| i)
        .collect()
}

/// Scale of each kept state, for the finite-difference steps and Newton's convergence test:
/// 10⁻³ of the range over which the model is close to linear in it (1 % slip for speeds and
/// deflections, 0.01 rad for angles, 1 % of the static load for loads).
pub(super) fn state_scales<T: Scalar>(
    model: &Model<T>,
    y: &[f64],
    kept: &[usize],
    speed: f64,
) -> Vec<f64> {
    let kinds = model.state_kinds();
    let u = speed.abs().max(1.0);
    kept.iter()
        .map(|&i| {
            let range = match kinds[i] {
                StateKind::Articulation(_) => 0.01,
                StateKind::ForwardSpeed | StateKind::LateralSpeed | StateKind::SpeedIntegral => {
                    0.01 * u
                }
                // 1 % slip at a 10 m lever.
                StateKind::YawRate | StateKind::ArticulationRate(_) => 0.001 * u,
                StateKind::WheelSpin(_) | StateKind::EngineSpeed => 0.01 * y[i].abs().max(1.0),
                StateKind::TyreDeflection(_) => 1e-3,
                StateKind::AxleLoad(_) => 0.01 * y[i].abs().max(1e3),
                StateKind::LoadTransfer(_) | StateKind::TyreRoll(_) => 100.0,
                StateKind::BodyRoll(_) => 0.01,
                StateKind::BodyRollRate(_) | StateKind::AxleRollRate(_) => 0.1,
                StateKind::AxleSteer(_) => 0.01,
                StateKind::Position | StateKind::Heading | StateKind::Driver => 1.0,
            };
            1e-3 * range
        })
        .collect()
}

/// (A, B, C, D).
pub(super) type Abcd = (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>);

/// The exact (A, B, C, D): the model in dual numbers, seeded along one state (or δ) at a time.
pub(super) struct Exact<'a> {
    model: Model<Dual>,
    kept: &'a [usize],
    y: Vec<Dual>,
    rates: Vec<Dual>,
    out: Vec<Dual>,
}

/// Values and derivatives of (ẋ_kept, y) along one direction.
pub(super) struct Column {
    f: Vec<f64>,
    df: Vec<f64>,
    g: Vec<f64>,
    dg: Vec<f64>,
}

impl Exact<'_> {
    pub(super) fn new<'a>(c: &Combination, point: OperatingPoint, kept: &'a [usize]) -> Exact<'a> {
        let model: Model<Dual> = model(c, point);
        let len = model.state_len();
        let m = model.response_names().len();
        Exact {
            model,
            kept,
            y: vec![Dual::of(0.0); len],
            rates: vec![Dual::of(0.0); len],
            out: vec![Dual::of(0.0); m],
        }
    }

    /// (ẋ_kept, y) and their derivatives at state `y`, steer `steer`, along the state `dir`
    /// (or δ when `None`).
    pub(super) fn column(&mut self, y: &[f64], steer: f64, dir: Option<usize>) -> Column {
        for (d, &v) in self.y.iter_mut().zip(y) {
            *d = Dual::of(v);
        }
        let mut offset = Dual::of(0.0);
        match dir {
            Some(i) => self.y[i] = variable(y[i], 1.0),
            None => offset = variable(0.0, 1.0),
        }
        self.model
            .set_steer_input(SteerInput::Constant { angle: steer });
        self.model.set_steer_offset(offset);
        self.model
            .responses(0.0, &self.y, &mut self.rates, &mut self.out);
        let f: Vec<(f64, f64)> = self.kept.iter().map(|&i| parts(self.rates[i])).collect();
        let g: Vec<(f64, f64)> = self.out.iter().map(|&o| parts(o)).collect();
        Column {
            f: f.iter().map(|p| p.0).collect(),
            df: f.iter().map(|p| p.1).collect(),
            g: g.iter().map(|p| p.0).collect(),
            dg: g.iter().map(|p| p.1).collect(),
        }
    }

    /// (ẋ_kept, y) at (y, steer).
    pub(super) fn eval(&mut self, y: &[f64], steer: f64) -> (Vec<f64>, Vec<f64>) {
        let c = self.column(y, steer, None);
        (c.f, c.g)
    }

    /// (A, B, C, D) at (y, steer).
    pub(super) fn jacobian(&mut self, y: &[f64], steer: f64) -> Abcd {
        let n = self.kept.len();
        let m = self.out.len();
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(m, n);
        for (j, &i) in self.kept.iter().enumerate() {
            let col = self.column(y, steer, Some(i));
            a.column_mut(j).copy_from_slice(&col.df);
            c.column_mut(j).copy_from_slice(&col.dg);
        }
        let col = self.column(y, steer, None);
        (a, DVector::from_vec(col.df), c, DVector::from_vec(col.dg))
    }
}

/// Central differences of (ẋ_kept, y) at perturbed states and steer angles (the cross-check
/// of [`Exact`]).
pub(super) struct Differences<'a> {
    model: &'a mut Model,
    kept: &'a [usize],
    rates: Vec<f64>,
    out: Vec<f64>,
}

impl Differences<'_> {
    pub(super) fn new<'a>(model: &'a mut Model, kept: &'a [usize]) -> Differences<'a> {
        let len = model.state_len();
        let m = model.response_names().len();
        Differences {
            model,
            kept,
            rates: vec![0.0; len],
            out: vec![0.0; m],
        }
    }

    /// (ẋ_kept, y) at state `y` and steer `steer`.
    pub(super) fn eval(&mut self, y: &[f64], steer: f64) -> (Vec<f64>, Vec<f64>) {
        self.model
            .set_steer_input(SteerInput::Constant { angle: steer });
        self.model.responses(0.0, y, &mut self.rates, &mut self.out);
        (
            self.kept.iter().map(|&i| self.rates[i]).collect(),
            self.out.clone(),
        )
    }

    /// Central difference of (ẋ_kept, y) along `dir` (a state index, or the steer when
    /// `None`) with step h; with `richardson`, (4 D(h/2) − D(h))/3.
    pub(super) fn derivative(
        &mut self,
        y: &[f64],
        steer: f64,
        dir: Option<usize>,
        h: f64,
        richardson: bool,
    ) -> (Vec<f64>, Vec<f64>) {
        let mut central = |h: f64| {
            let mut yp = y.to_vec();
            let mut ym = y.to_vec();
            let (mut sp, mut sm) = (steer, steer);
            match dir {
                Some(i) => {
                    yp[i] += h;
                    ym[i] -= h;
                }
                None => {
                    sp += h;
                    sm -= h;
                }
            }
            let (fp, gp) = self.eval(&yp, sp);
            let (fm, gm) = self.eval(&ym, sm);
            let d = |p: &[f64], m: &[f64]| -> Vec<f64> {
                p.iter().zip(m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
            };
            (d(&fp, &fm), d(&gp, &gm))
        };
        let (f1, g1) = central(h);
        if !richardson {
            return (f1, g1);
        }
        let (f2, g2) = central(0.5 * h);
        let r = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| (4.0 * b - a) / 3.0).collect()
        };
        (r(&f1, &f2), r(&g1, &g2))
    }

    /// (A, B, C, D) at (y, steer).
    pub(super) fn jacobian(
        &mut self,
        y: &[f64],
        steer: f64,
        steps: &[f64],
        richardson: bool,
    ) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let n = self.kept.len();
        let m = self.out.len();
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(m, n);
        for (j, &i) in self.kept.to_vec().iter().enumerate() {
            let (f, g) = self.derivative(y, steer, Some(i), steps[j], richardson);
            a.column_mut(j).copy_from_slice(&f);
            c.column_mut(j).copy_from_slice(&g);
        }
        let (f, g) = self.derivative(y, steer, None, 1e-5, richardson);
        (a, DVector::from_vec(f), c, DVector::from_vec(g))
    }
}
