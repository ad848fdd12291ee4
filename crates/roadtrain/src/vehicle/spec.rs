//! The vehicle file as written by people: TOML, every length in metres measured **rearward
//! from the front of the unit's body**, so a station reads like a tape measure along the unit.
//! `docs/vehicle-format.md` documents every key; [`super::Combination`] is the validated,
//! simulation-ready form (stations relative to each unit's centre of gravity, forward positive).

use serde::{Deserialize, Serialize};

/// A whole combination: the towing unit first, then each towed unit in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Short identifier, used in reports and file names.
    pub name: String,
    /// One line for humans.
    #[serde(default)]
    pub description: String,
    /// The file describes an idealised model for checking the equations (a tow vehicle a
    /// thousand times heavier than its trailer, near-rigid tyres): values outside the
    /// physical ranges of docs/vehicle-format.md ("Plausibility") are warnings instead of
    /// errors. Finiteness, signs and geometry are checked as always.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub idealised: bool,
    /// How the normal loads follow the motion (default: lagged, τ = 20 ms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loads: Option<LoadsSpec>,
    /// The speed controller's law, gains and limits (default: PI, 2 /s, 1 /s², 2 m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_control: Option<SpeedControlSpec>,
    /// How drive and brake reach the road: `"wheel_spin"` (default; torques on spinning
    /// wheels, forces from longitudinal slip) or `"applied"` (forces at the contacts, no wheel
    /// spin; linear tyres only).
    #[serde(default, skip_serializing_if = "LongitudinalForces::is_default")]
    pub longitudinal_forces: LongitudinalForces,
    /// Engine, clutch, gearbox and final drive to the driven axles (none: the speed
    /// controller's force reaches the driven hubs directly).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub powertrain: Option<PowertrainSpec>,
    /// How a deceleration demand is shared among the braked hubs: `"static"` (default) in
    /// proportion to their static axle loads, `"load_sensing"` in proportion to the axle loads
    /// of the moment (an electronic braking system's load-dependent distribution).
    #[serde(default, skip_serializing_if = "BrakeDistribution::is_default")]
    pub brake_distribution: BrakeDistribution,
    /// How the units roll: `"quasi-static"` (default; the steady roll balance in every
    /// evaluation, `loads.rs`) or `"dynamic"` (roll degrees of freedom, `roll.rs`).
    #[serde(default, skip_serializing_if = "RollModel::is_default")]
    pub roll: RollModel,
    /// How the wheels turn: `"dynamic"` (default; every hub a spin degree of freedom, tyres
    /// with longitudinal relaxation) or `"quasi-static"` (no spin: each hub's slip solved from
    /// its torque balance, `wheel_slip.rs`; a fidelity level for screening studies).
    #[serde(default, skip_serializing_if = "WheelModel::is_default")]
    pub wheels: WheelModel,
    /// Units from the front (towing unit) to the rear.
    pub units: Vec<UnitSpec>,
}

/// How drive and brake reach the road (`docs/model.md`, "Traction, free rolling and braking").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LongitudinalForces {
    /// Drive and brake torques on the hubs, whose spin sets the longitudinal slip.
    #[default]
    WheelSpin,
    /// The hub's net torque over its rolling radius acts at its tyres' contacts as a
    /// longitudinal force, shared equally (an axle-force input, as single-track models take
    /// it); no spin dynamics. Linear tyres only.
    Applied,
}

impl LongitudinalForces {
    fn is_default(&self) -> bool {
        *self == LongitudinalForces::WheelSpin
    }
}

/// How a deceleration demand is shared among the braked hubs (`docs/model.md`, "Braking").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BrakeDistribution {
    /// In proportion to the static axle loads: a fixed brake balance.
    #[default]
    Static,
    /// In proportion to the axle loads of the moment (the load states): an EBS's
    /// load-dependent distribution, which follows the pitch transfer of braking.
    LoadSensing,
}

impl BrakeDistribution {
    fn is_default(&self) -> bool {
        *self == BrakeDistribution::Static
    }
}

/// How the units roll (`docs/model.md`, "Roll").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RollModel {
    /// Each roll-coupled group's roll angle balances its roll moment in every evaluation,
    /// the suspensions rigid in series with rigid tyres (the planar paper's level).
    #[default]
    #[serde(rename = "quasi-static", alias = "quasi_static")]
    QuasiStatic,
    /// The sprung mass of each roll body and every axle's unsprung mass roll as degrees of
    /// freedom against the suspensions (stiffness, damping) and the tyres' vertical stiffness.
    #[serde(rename = "dynamic")]
    Dynamic,
}

impl RollModel {
    fn is_default(&self) -> bool {
        *self == RollModel::QuasiStatic
    }
}

/// How the wheels turn (`docs/model.md`, "Quasi-static wheels").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum WheelModel {
    /// Every hub spins against its tyres' longitudinal forces (I Ω̇ = T − r ΣF_x − T_resist).
    #[default]
    #[serde(rename = "dynamic")]
    Dynamic,
    /// No spin degree of freedom: each hub's rolling speed solved from its torque balance in
    /// every evaluation, its spin inertia rolling with its contacts, rolling resistance on
    /// the tyres' loads of the moment.
    #[serde(rename = "quasi-static", alias = "quasi_static")]
    QuasiStatic,
}

impl WheelModel {
    fn is_default(&self) -> bool {
        *self == WheelModel::Dynamic
    }

    /// The model a setting names: `dynamic` or `quasi-static` (also `quasi_static`).
    pub fn parse(name: &str) -> Result<WheelModel, String> {
        match name {
            "dynamic" => Ok(WheelModel::Dynamic),
            "quasi-static" | "quasi_static" => Ok(WheelModel::QuasiStatic),
            other => Err(format!(
                "`{other}` is not a wheel model: use `dynamic` or `quasi-static`"
            )),
        }
    }
}

/// The `powertrain` table (`docs/vehicle-format.md`, "Powertrain"; `powertrain.rs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowertrainSpec {
    /// Engine full-load curve: `[speed rpm, torque N·m]` pairs, speeds increasing; above the
    /// last speed the torque falls linearly to zero over 5 % of it (the governor's cut-off).
    #[serde(deserialize_with = "pairs")]
    pub torque_curve_rpm_n_m: Vec<[f64; 2]>,
    /// Idle speed \[rpm\].
    pub idle_rpm: f64,
    /// Inertia of the engine, flywheel, clutch and gearbox input \[kg·m²\].
    pub inertia_kg_m2: f64,
    /// Engine drag torque at closed throttle (engine brake) \[N·m\].
    pub drag_torque_n_m: f64,
    /// Braking torque beyond the drag that brings the engine down to the new gear's speed
    /// during an upshift (engine and countershaft brakes) \[N·m\] (default: the curve's peak
    /// torque).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shift_brake_torque_n_m: Option<f64>,
    /// Gear ratios, first gear first, decreasing.
    pub gear_ratios: Vec<f64>,
    /// Efficiency of each gear \[-\] (default 0.98 each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear_efficiencies: Option<Vec<f64>>,
    /// Final-drive (axle) ratio.
    pub final_drive_ratio: f64,
    /// Final-drive efficiency \[-\] (default 0.96).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_drive_efficiency: Option<f64>,
    /// Clutch torque capacity \[N·m\].
    pub clutch_capacity_n_m: f64,
    /// Time the clutch takes from open to its capacity at a launch \[s\].
    pub clutch_engagement_s: f64,
    /// Engine speed the launch governor holds while the clutch slips \[rpm\].
    pub launch_rpm: f64,
    /// Engine speed at which the gearbox shifts up \[rpm\].
    pub upshift_rpm: f64,
    /// Engine speed at which it shifts down \[rpm\].
    pub downshift_rpm: f64,
    /// Shift time, no torque at the wheels \[s\].
    pub shift_time_s: f64,
    /// Time over which an automated gearbox ramps the engine torque down to zero before it
    /// opens the clutch for a shift \[s\] (default 0.15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_ramp_down_s: Option<f64>,
    /// Time over which it ramps the torque back up after the clutch has closed in the new gear
    /// \[s\] (default 0.25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_ramp_up_s: Option<f64>,
    /// Gear to start from rest in, 1 = first (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_gear: Option<usize>,
    /// Traction control (default true): the drive asks no more than a share of the driven
    /// tyres' peak force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traction_control: Option<bool>,
    /// That share \[-\] (default 0.95).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traction_control_share: Option<f64>,
}

/// The normal-load model of a vehicle file (`docs/model.md`, "Normal loads").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadsSpec {
    /// `static` (no transfer), `lagged` (first-order lag to the quasi-static loads) or
    /// `iterated` (the quasi-static loads solved in every evaluation).
    pub model: LoadModelKind,
    /// Lagged: time constant \[s\] (default 0.02).
    #[serde(default)]
    pub time_constant_s: Option<f64>,
    /// Lagged: fixed-point passes from the lagged loads in each evaluation (default 1).
    #[serde(default)]
    pub corrections: Option<usize>,
    /// Lagged: how a correction pass finds the tyre forces at its loads, `evaluated` (the
    /// tyres again, the default) or `linearised` (on the line through the first pass's forces
    /// and their slopes in the load).
    #[serde(default)]
    pub correction: Option<LoadCorrection>,
    /// Iterated: convergence tolerance on every axle load and transfer \[N\] (default 0.001).
    #[serde(default)]
    pub tolerance_n: Option<f64>,
}

/// The speed controller of a vehicle file (`docs/vehicle-format.md`, "Top level").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedControlSpec {
    /// `pi` (default) or `p`.
    #[serde(default)]
    pub law: SpeedLawKind,
    /// Proportional gain \[1/s\]: force k_p·m·e (default 2).
    #[serde(default)]
    pub kp_1_s: Option<f64>,
    /// Integral gain \[1/s²\] (`pi` only; default 1).
    #[serde(default)]
    pub ki_1_s2: Option<f64>,
    /// Force limit as an acceleration of the whole mass \[m/s²\] (default 2).
    #[serde(default)]
    pub max_acceleration_m_s2: Option<f64>,
    /// Force limit \[N\], instead of `max_acceleration_m_s2`.
    #[serde(default)]
    pub max_force_n: Option<f64>,
    /// Negative demand as negative drive torque on the driven axles (default false: the
    /// service brakes take it).
    #[serde(default)]
    pub negative_drive: bool,
}

/// Speed-control law names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedLawKind {
    /// Proportional–integral.
    #[default]
    Pi,
    /// Proportional only.
    P,
}

/// How a load correction pass finds the tyre forces at its loads (`docs/model.md`, "Normal
/// loads").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadCorrection {
    /// The tyres evaluated again at the corrected loads.
    #[default]
    Evaluated,
    /// The Magic Formula tyres evaluated four at a time take their forces from the straight
    /// line through the first pass's forces with their slopes in the load (computed with
    /// them, forward mode): F(N₀) + ∂F/∂F_z·(N₁ − N₀). One tyre evaluation per right-hand
    /// side; it differs from `Evaluated` by the second-order term in the load change.
    #[serde(alias = "linearized")]
    Linearised,
}

/// Normal-load model names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadModelKind {
    /// Static loads only.
    Static,
    /// State variables lagging the quasi-static loads.
    Lagged,
    /// Quasi-static loads by fixed-point iteration.
    Iterated,
}

/// One rigid unit of the chain: truck, tractor, dolly, semitrailer, trailer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitSpec {
    /// Unique name of the unit (`truck`, `dolly`, `semitrailer`).
    pub name: String,
    /// Mass \[kg\].
    pub mass_kg: f64,
    /// Yaw moment of inertia about the vertical axis through the centre of gravity \[kg·m²\].
    pub yaw_inertia_kg_m2: f64,
    /// Station of the centre of gravity \[m\], rearward from the body front.
    pub cog_x_m: f64,
    /// Height of the centre of gravity above the ground \[m\].
    pub cog_height_m: f64,
    /// Plan-view body outline used for swept paths.
    pub body: BodySpec,
    /// Coupling at the front of a towed unit (kingpin or drawbar eye); absent on the towing unit.
    #[serde(default)]
    pub front_coupling: Option<CouplingSpec>,
    /// Coupling at the rear of a towing unit (fifth wheel or hitch); absent on the last unit.
    #[serde(default)]
    pub rear_coupling: Option<CouplingSpec>,
    /// Axles, in any order.
    pub axles: Vec<AxleSpec>,
    /// Aerodynamic drag on the unit (none if absent).
    #[serde(default)]
    pub aero: Option<AeroSpec>,
    /// Dynamic roll: roll moment of inertia of the unit's sprung mass about the longitudinal
    /// axis through its centre of gravity \[kg·m²\] (default: a uniform box of the body's
    /// width and twice the sprung centre's height above the roll axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_inertia_kg_m2: Option<f64>,
}

/// Aerodynamic drag of a unit: F = ½ ρ C_d A u|u| against the unit's forward air speed u (still
/// air) at a station on its centreline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    /// Drag area C_d·A \[m²\].
    pub drag_area_m2: f64,
    /// Station where the drag acts \[m\], rearward from the body front (default 0: the front
    /// face).
    #[serde(default)]
    pub x_m: f64,
    /// Air density \[kg/m³\] (default 1.225, the ISA sea-level value).
    #[serde(default = "default_air_density")]
    pub air_density_kg_m3: f64,
}

fn default_air_density() -> f64 {
    1.225
}

/// Rectangular plan-view outline of a unit's body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Overall length \[m\]; the body spans stations 0 … `length_m`.
    pub length_m: f64,
    /// Overall width \[m\], centred on the unit's longitudinal axis.
    pub width_m: f64,
}

/// Kind of a coupling half. A fifth wheel takes a kingpin; a hitch takes a drawbar eye.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CouplingKind {
    /// Rear of a towing unit: carries the vertical load of the kingpin that sits on it.
    FifthWheel,
    /// Front of a semitrailer: rests on a fifth wheel.
    Kingpin,
    /// Rear of a towing unit: a pin or jaw for a drawbar eye.
    Hitch,
    /// Front of a full-trailer dolly: a hinged drawbar, carries no vertical load.
    DrawbarEye,
    /// Front of a centre-axle trailer: a rigid drawbar that carries vertical load.
    RigidDrawbar,
}

impl CouplingKind {
    /// Whether this half sits at the rear of a towing unit.
    pub fn is_rear_half(self) -> bool {
        matches!(self, CouplingKind::FifthWheel | CouplingKind::Hitch)
    }

    /// Whether a rear half `self` accepts the front half `front`.
    pub fn mates_with(self, front: CouplingKind) -> bool {
        matches!(
            (self, front),
            (CouplingKind::FifthWheel, CouplingKind::Kingpin)
                | (CouplingKind::Hitch, CouplingKind::DrawbarEye)
                | (CouplingKind::Hitch, CouplingKind::RigidDrawbar)
        )
    }

    /// Whether a front half of this kind transmits vertical load to the towing unit.
    pub fn carries_vertical_load(self) -> bool {
        matches!(self, CouplingKind::Kingpin | CouplingKind::RigidDrawbar)
    }

    /// The name used in vehicle files.
    pub fn name(self) -> &'static str {
        match self {
            CouplingKind::FifthWheel => "fifth_wheel",
            CouplingKind::Kingpin => "kingpin",
            CouplingKind::Hitch => "hitch",
            CouplingKind::DrawbarEye => "drawbar_eye",
            CouplingKind::RigidDrawbar => "rigid_drawbar",
        }
    }
}

/// One coupling half.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingSpec {
    /// What kind of coupling half this is.
    pub kind: CouplingKind,
    /// Station of the hinge \[m\], rearward from the body front.
    pub x_m: f64,
    /// Height of the hinge above the ground \[m\] (used by load transfer).
    #[serde(default)]
    pub height_m: f64,
    /// Fifth wheel, dynamic roll: the roll stiffness between the units it joins
    /// \[N·m/rad\] (default: rigid in roll, the two units one roll body).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_stiffness_n_m_per_rad: Option<f64>,
    /// Fifth wheel with a roll stiffness: the free play in roll, end to end \[deg\]
    /// (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_lash_deg: Option<f64>,
}

/// Tyres on each side of an axle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TyreLayout {
    /// One tyre per side.
    #[default]
    Single,
    /// Twin tyres per side, `dual_spacing_m` apart centre to centre.
    Dual,
    /// One tyre at the axle's centreline standing for all its wheels (a single-track model's
    /// lumped axle): the tyre data are the whole axle's (its stiffness, its load). The half
    /// track still sets the lateral load transfer, which shifts load between the two halves
    /// of that tyre.
    Lumped,
}

/// How an axle is steered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SteeringKind {
    /// Not steered.
    #[default]
    Fixed,
    /// Steered by the driver's road-wheel angle (towing unit only).
    Driver,
    /// Command steer: road-wheel angle = `command_ratio` × articulation angle of `command_hinge`.
    Command,
    /// Self-steering (castor) axle: the tyres' side forces acting at the castor trail steer it
    /// against a centring spring and a damper.
    #[serde(rename = "self")]
    SelfSteering,
}

/// One axle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxleSpec {
    /// Station of the axle \[m\], rearward from the body front.
    pub x_m: f64,
    /// Lateral distance from the centre line to the steering axis (kingpin) at the ground, or
    /// to the tyre centre (single) or twin-pair centre (dual) of an unsteered axle \[m\].
    pub half_track_m: f64,
    /// Single or dual tyres per side.
    #[serde(default)]
    pub tyres: TyreLayout,
    /// Centre-to-centre spacing of twin tyres \[m\] (dual only).
    #[serde(default)]
    pub dual_spacing_m: Option<f64>,
    /// How the axle is steered.
    #[serde(default)]
    pub steering: SteeringKind,
    /// Driver-steered: left and right angles from Ackermann geometry (default true).
    #[serde(default)]
    pub ackermann: Option<bool>,
    /// Driver-steered with Ackermann: wheelbase of the Ackermann geometry \[m\]; default: the
    /// distance to the load-weighted centre of the unit's fixed axles.
    #[serde(default)]
    pub steer_wheelbase_m: Option<f64>,
    /// Command steer: the hinge (1 = first coupling) whose articulation angle drives the axle.
    #[serde(default)]
    pub command_hinge: Option<usize>,
    /// Command steer: road-wheel angle per articulation angle \[rad/rad\].
    #[serde(default)]
    pub command_ratio: Option<f64>,
    /// Self-steering: castor trail, the lever of the tyres' side forces about the kingpins
    /// \[m\] (default 0.15).
    #[serde(default)]
    pub castor_trail_m: Option<f64>,
    /// Self-steering: centring stiffness of the axle's steering \[N·m/rad\] (default 2.0e4).
    #[serde(default)]
    pub centring_stiffness_n_m_per_rad: Option<f64>,
    /// Self-steering: steering damper \[N·m·s/rad\] (default 5.0e3).
    #[serde(default)]
    pub steer_damping_n_m_s_per_rad: Option<f64>,
    /// Self-steering: largest road-wheel angle either way \[deg\] (default 20).
    #[serde(default)]
    pub steer_lock_deg: Option<f64>,
    /// Self-steering: above this forward speed of the towing unit the axle is locked straight
    /// \[km/h\] (default: never locked).
    #[serde(default)]
    pub steer_lock_speed_kmh: Option<f64>,
    /// Kingpin offset at the ground (scrub radius), outboard positive \[m\].
    #[serde(default)]
    pub scrub_radius_m: f64,
    /// Whether the axle is driven.
    #[serde(default)]
    pub driven: bool,
    /// Whether the axle has brakes.
    #[serde(default = "yes")]
    pub braked: bool,
    /// Fitted with anti-lock braking (default: every braked axle is; a run's ABS switch
    /// turns the controllers on).
    #[serde(default)]
    pub abs: Option<bool>,
    /// Axles with the same group name share their group's static load by `load_share`.
    #[serde(default)]
    pub group: Option<String>,
    /// Relative share of the group's static load (default 1).
    #[serde(default)]
    pub load_share: Option<f64>,
    /// The axle's static load \[N\], given instead of derived from the statics (every axle
    /// of the file, or none).
    #[serde(default)]
    pub static_load_n: Option<f64>,
    /// Driven axle: open or locked differential (default open).
    #[serde(default)]
    pub differential: Differential,
    /// Largest brake torque one hub (one side) can apply \[N·m\] (default: no limit).
    #[serde(default)]
    pub max_brake_torque_n_m: Option<f64>,
    /// Roll stiffness of the axle's suspension \[N·m/rad\] (default 1.0e6).
    #[serde(default = "default_roll_stiffness")]
    pub roll_stiffness_n_m_per_rad: f64,
    /// Height of the axle's roll centre above the ground \[m\] (default 0.7).
    #[serde(default = "default_roll_centre")]
    pub roll_centre_height_m: f64,
    /// Dynamic roll: the suspension's roll damping \[N·m·s/rad\] (default 4.0e4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_damping_n_m_s_per_rad: Option<f64>,
    /// Dynamic roll: the axle's unsprung mass (axle, wheels, tyres, brakes) \[kg\]
    /// (default 800 with single tyres, 1 100 with twins).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsprung_mass_kg: Option<f64>,
    /// Dynamic roll: height of the unsprung mass's centre \[m\] (default: the tyre's
    /// rolling radius).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsprung_cog_height_m: Option<f64>,
    /// Dynamic roll: the unsprung mass's roll inertia about its centre on the ground
    /// \[kg·m²\] (default: the unsprung mass × the half track squared).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsprung_roll_inertia_kg_m2: Option<f64>,
    /// The tyre fitted to every wheel position of this axle.
    pub tyre: TyreField,
}

impl AxleSpec {
    /// The axle's unsprung mass \[kg\]: the file's, else 800 kg (1 100 kg with twin tyres).
    pub fn unsprung_mass(&self) -> f64 {
        self.unsprung_mass_kg.unwrap_or(match self.tyres {
            TyreLayout::Dual => 1100.0,
            _ => 800.0,
        })
    }
}

fn yes() -> bool {
    true
}

/// Tyre model names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TyreModelKind {
    /// Linear slip stiffnesses, saturated at the friction circle.
    Linear,
    /// Brush (Fiala) model with combined slip and load-dependent stiffness.
    Brush,
    /// Pacejka Magic Formula 5.2 from a `.tir` file (`file`).
    MagicFormula,
}

/// Whether a tyre's force is bounded by friction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionLimit {
    /// The force is bounded by the tyre's friction (the friction circle μF_z of a linear tyre).
    #[default]
    Limited,
    /// No bound: the linear tyre's force grows with slip without end, as in the linear
    /// single-track models of the literature (linear tyres only).
    None,
    /// The longitudinal force as the slip (or the applied force) gives it, the side force
    /// scaled by the friction it leaves, √(1 − (F_x/μF_z)²), none where |F_x| ≥ μF_z: the
    /// combined-slip law of Ghandriz et al. 2020 (linear tyres only).
    LongitudinalFirst,
}

/// The `tyre` key of an axle: a `.tir` file name (Magic Formula with default wheel data) or a
/// table of parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum TyreField {
    /// `tyre = "file.tir"`.
    File(String),
    /// `tyre = { model = …, … }`.
    Spec(TyreSpec),
}

impl TyreField {
    /// The parameters, a bare file name read as a Magic Formula tyre with default wheel data.
    pub fn spec(&self) -> TyreSpec {
        match self {
            TyreField::Spec(s) => s.clone(),
            TyreField::File(f) => TyreSpec {
                file: Some(f.clone()),
                ..TyreSpec::of(TyreModelKind::MagicFormula)
            },
        }
    }
}

impl<'de> Deserialize<'de> for TyreField {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = TyreField;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a .tir file name or a table of tyre parameters")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<TyreField, E> {
                Ok(TyreField::File(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, m: A) -> Result<TyreField, A::Error> {
                TyreSpec::deserialize(serde::de::value::MapAccessDeserializer::new(m))
                    .map(TyreField::Spec)
            }
        }
        d.deserialize_any(V)
    }
}

/// Tyre parameters, per tyre. Which keys apply depends on `model`; `docs/vehicle-format.md`
/// lists them with their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreSpec {
    /// Which tyre model.
    pub model: TyreModelKind,
    /// Magic Formula: the `.tir` file, relative to the vehicle file (or a shipped tyre's name).
    #[serde(default)]
    pub file: Option<String>,
    /// Linear / brush: cornering stiffness of one tyre \[N/rad\] (brush: at `nominal_load_n`).
    #[serde(default)]
    pub cornering_stiffness_n_per_rad: Option<f64>,
    /// Linear / brush: longitudinal slip stiffness \[N per unit slip\]; default 0.95 × the
    /// cornering stiffness per radian.
    #[serde(default)]
    pub longitudinal_stiffness_n: Option<f64>,
    /// The peak friction this tyre realises on the dry road (the road of friction
    /// [`crate::DRY_ROAD_FRICTION`] = 0.8), at its static load, in both directions \[-\]
    /// (default 0.8). On a road of friction μ it realises `friction_coefficient` × μ / 0.8.
    /// Linear and brush tyres take it as their friction limit; a Magic Formula tyre's LMUX and
    /// LMUY are scaled so that its realised peaks (max |F_x|/F_z over κ ∈ [−1, 1], max
    /// |F_y|/F_z over α ∈ [−90°, 90°]) at its static load equal it.
    #[serde(default = "default_friction")]
    pub friction_coefficient: f64,
    /// Linear: `"limited"` (default) bounds the force by μF_z; `"none"` leaves it linear at
    /// any slip; `"longitudinal_first"` scales the side force by √(1 − (F_x/μF_z)²).
    #[serde(default)]
    pub friction: FrictionLimit,
    /// Brush: load at which the stiffnesses are given \[N\] (default: the static tyre load).
    #[serde(default)]
    pub nominal_load_n: Option<f64>,
    /// Brush: exponent p of K(F_z) = K_nom·(F_z/F_nom)^p \[-\] (default 0.8).
    #[serde(default)]
    pub load_exponent: Option<f64>,
    /// Removed (it multiplied LMUX and LMUY, which is not the friction a tyre realises): a
    /// file that gives it is refused with a message that says what replaced it,
    /// `friction_coefficient`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_scale: Option<f64>,
    /// Effective rolling radius r_e \[m\] (default: Magic Formula UNLOADED_RADIUS − F_z,nom/(3
    /// VERTICAL_STIFFNESS); others 0.5 m).
    #[serde(default)]
    pub rolling_radius_m: Option<f64>,
    /// Section width of the tyre \[m\] (default: Magic Formula WIDTH; others 0.3 m); places
    /// the tyre's edges for swept paths and the driver's reference point.
    #[serde(default)]
    pub width_m: Option<f64>,
    /// Spin inertia of the wheel with its share of brake and hub \[kg·m²\] (default 12).
    #[serde(default = "default_spin_inertia")]
    pub spin_inertia_kg_m2: f64,
    /// Rolling-resistance coefficient f_r: torque f_r·F_z·r_e against rolling \[-\]
    /// (default 0.006).
    #[serde(default = "default_rolling_resistance")]
    pub rolling_resistance: f64,
    /// Vertical stiffness of one tyre \[N/m\] (default: Magic Formula VERTICAL_STIFFNESS;
    /// others 8.0e5). Dynamic roll: the axle's tyres roll on it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical_stiffness_n_per_m: Option<f64>,
    /// Lateral relaxation length σ_α \[m\] (default 0.6; 0 = no lag).
    #[serde(default = "default_sigma_lateral")]
    pub relaxation_length_lateral_m: f64,
    /// Longitudinal relaxation length σ_κ \[m\] (default 0.3; 0 = no lag).
    #[serde(default = "default_sigma_longitudinal")]
    pub relaxation_length_longitudinal_m: f64,
}

impl TyreSpec {
    /// Every optional key at its default.
    pub fn of(model: TyreModelKind) -> Self {
        TyreSpec {
            model,
            file: None,
            cornering_stiffness_n_per_rad: None,
            longitudinal_stiffness_n: None,
            friction_coefficient: default_friction(),
            friction: FrictionLimit::Limited,
            nominal_load_n: None,
            load_exponent: None,
            friction_scale: None,
            rolling_radius_m: None,
            width_m: None,
            vertical_stiffness_n_per_m: None,
            spin_inertia_kg_m2: default_spin_inertia(),
            rolling_resistance: default_rolling_resistance(),
            relaxation_length_lateral_m: default_sigma_lateral(),
            relaxation_length_longitudinal_m: default_sigma_longitudinal(),
        }
    }
}

fn default_friction() -> f64 {
    0.8
}
fn default_spin_inertia() -> f64 {
    12.0
}
fn default_rolling_resistance() -> f64 {
    0.006
}
fn default_sigma_lateral() -> f64 {
    0.6
}
fn default_sigma_longitudinal() -> f64 {
    0.3
}
fn default_roll_stiffness() -> f64 {
    1.0e6
}
fn default_roll_centre() -> f64 {
    0.7
}

/// Differential of a driven axle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Differential {
    /// Open: equal torque to the left and right hub, which spin freely of each other.
    #[default]
    Open,
    /// Locked: the axle's hubs turn together (one spin degree of freedom).
    Locked,
}

/// `[[a, b], …]`, every point exactly two numbers (a point of three values was read as its
/// first two).
fn pairs<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    let rows: Vec<Vec<f64>> = Deserialize::deserialize(d)?;
    rows.into_iter()
        .enumerate()
        .map(|(k, r)| match r.as_slice() {
            [a, b] => Ok([*a, *b]),
            _ => Err(serde::de::Error::custom(format!(
                "point {} has {} values: each point is [rpm, N·m]",
                k + 1,
                r.len()
            ))),
        })
        .collect()
}
