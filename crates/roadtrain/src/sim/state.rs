//! The state vector's layout (`docs/model.md`, the state vector): what each entry is and where
//! each part starts.

/// What one entry of the state vector is (`docs/model.md`, the state vector).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateKind {
    /// World position x or y of the towing unit's origin \[m\] (ignorable).
    Position,
    /// Heading ψ of the towing unit \[rad\] (ignorable).
    Heading,
    /// Articulation angle φ_j of hinge j (1 = between units 0 and 1) \[rad\].
    Articulation(usize),
    /// Forward speed of the towing unit \[m/s\].
    ForwardSpeed,
    /// Lateral speed of the towing unit's origin \[m/s\].
    LateralSpeed,
    /// Yaw rate of the towing unit \[rad/s\].
    YawRate,
    /// Articulation rate φ̇_j \[rad/s\].
    ArticulationRate(usize),
    /// Integral of the speed controller's error \[m\].
    SpeedIntegral,
    /// Spin speed of hub h \[rad/s\].
    WheelSpin(usize),
    /// Relaxation deflection (longitudinal, lateral) of wheel w \[m\].
    TyreDeflection(usize),
    /// Lagged load of axle k \[N\].
    AxleLoad(usize),
    /// Lagged lateral load transfer of axle k \[N\].
    LoadTransfer(usize),
    /// Road-wheel angle of self-steering axle k \[rad\].
    AxleSteer(usize),
    /// Path-follower states (station, ∫e, road-wheel angle).
    Driver,
    /// Engine speed \[rad/s\] (with a powertrain).
    EngineSpeed,
    /// Dynamic roll: lateral load transfer of axle k, from its tyres' roll deflection
    /// (in the load-transfer block) \[N\].
    TyreRoll(usize),
    /// Dynamic roll: sprung roll angle of roll body b \[rad\].
    BodyRoll(usize),
    /// Dynamic roll: sprung roll rate of roll body b \[rad/s\].
    BodyRollRate(usize),
    /// Dynamic roll: roll rate of axle k on its tyres \[rad/s\].
    AxleRollRate(usize),
}

/// Where each part of the state vector starts.
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    pub(super) integral: usize,
    pub(super) spin: usize,
    pub(super) deflection: usize,
    pub(super) load: usize,
    pub(super) transfer: usize,
    /// Road-wheel angle of each self-steering axle.
    pub(super) castor: usize,
    /// Driver states: path station s, ∫e, actual road-wheel angle.
    pub(super) driver: usize,
    /// Engine speed (with a powertrain).
    pub(super) engine: usize,
    /// Dynamic roll's states (`roll.rs`), to the end.
    pub(super) roll: usize,
    pub(super) len: usize,
}

impl Layout {
    pub(super) fn new(
        n: usize,
        hubs: usize,
        wheels: usize,
        axles: usize,
        castors: usize,
        engine: bool,
        roll: usize,
    ) -> Self {
        let integral = 2 * n + 4;
        let spin = integral + 1;
        let deflection = spin + hubs;
        let load = deflection + 2 * wheels;
        let transfer = load + axles;
        let castor = transfer + axles;
        Layout {
            integral,
            spin,
            deflection,
            load,
            transfer,
            castor,
            driver: castor + castors,
            engine: castor + castors + 3,
            roll: castor + castors + 3 + usize::from(engine),
            len: castor + castors + 3 + usize::from(engine) + roll,
        }
    }
}
