//! Recorded time series of a simulation: a struct of named columns, each with its unit, plus
//! the events met and why the run stopped. `docs/output-columns.md` lists every column.

/// One recorded channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Name with the unit in it, e.g. `unit1_ay_m_s2`.
    pub name: String,
    /// SI unit, e.g. `m/s²`.
    pub unit: &'static str,
    /// Samples, one per recorded time.
    pub values: Vec<f64>,
}

/// Why a simulation ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// Reached the requested end time.
    EndTime,
    /// An articulation angle passed the limit with the towing side of the hinge turned
    /// further than the towed side: the unit ahead folds round (jackknife).
    Jackknife {
        /// Hinge (1 = first coupling).
        hinge: usize,
        /// The limit \[rad\].
        limit: f64,
    },
    /// An articulation angle passed the limit with the towed unit turned further than the
    /// unit ahead: the trailer swings out.
    TrailerSwing {
        /// Hinge (1 = first coupling).
        hinge: usize,
        /// The limit \[rad\].
        limit: f64,
    },
    /// A wheel lifted and the run was set to stop on wheel lift.
    WheelLift {
        /// What lifted.
        detail: String,
    },
    /// Dynamic roll: a roll-coupled group rolled over — every axle but a steer axle lifted
    /// its wheels on one side, or a body's roll angle passed the limit.
    Rollover {
        /// Which group or body, and how.
        detail: String,
    },
    /// The towing unit's forward speed fell to the stop speed.
    Stopped {
        /// Stop speed \[m/s\].
        speed: f64,
    },
    /// The solution stopped being finite or the step size collapsed.
    Diverged {
        /// What the integrator reported.
        reason: String,
    },
    /// The run used up its step budget or its in-memory output budget
    /// ([`crate::sim::Settings::step_budget`], [`crate::sim::MAX_VALUES_IN_MEMORY`]).
    Budget {
        /// Which budget, in words.
        what: String,
    },
    /// A run with quasi-static wheels asked for what only spinning wheels can do (a hub's
    /// torque beyond its tyres' peak, or a device that works on the spin; `wheel_slip.rs`).
    WheelModel {
        /// What, when and where, in words.
        reason: String,
    },
    /// The caller stopped the run: its output sink failed (a full disk, a closed pipe) or a
    /// signal asked it to stop.
    Interrupted {
        /// Why, in words.
        reason: String,
    },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::EndTime => write!(f, "reached the end time"),
            StopReason::Jackknife { hinge, limit } => write!(
                f,
                "jackknife: articulation angle {hinge} passed ±{:.1}°",
                limit.to_degrees()
            ),
            StopReason::TrailerSwing { hinge, limit } => write!(
                f,
                "trailer swing: articulation angle {hinge} passed ±{:.1}° with the towed unit swinging out",
                limit.to_degrees()
            ),
            StopReason::WheelLift { detail } => write!(f, "wheel lift: {detail}"),
            StopReason::Rollover { detail } => write!(f, "rollover: {detail}"),
            StopReason::Stopped { speed } => {
                write!(f, "stopped: forward speed fell to {speed} m/s")
            }
            StopReason::Diverged { reason } => write!(f, "diverged: {reason}"),
            StopReason::Budget { what } => write!(f, "budget exhausted: {what}"),
            StopReason::Interrupted { reason } => write!(f, "interrupted: {reason}"),
            StopReason::WheelModel { reason } => write!(f, "not for this wheel model: {reason}"),
        }
    }
}

/// Something that happened during a run without (necessarily) ending it.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// When \[s\].
    pub time: f64,
    /// What, in words: e.g. "wheel lift: semitrailer axle 3, left".
    pub what: String,
}

/// A recorded run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Columns; the first is `t_s`. A streamed run ([`crate::sim::simulate_streaming`]) has
    /// the names and units only: its samples went to the sink.
    pub columns: Vec<Column>,
    /// Samples recorded (kept in `columns`, or streamed).
    pub samples: usize,
    /// Why the run ended.
    pub stop: StopReason,
    /// Time at which it ended \[s\].
    pub stop_time: f64,
    /// Events met, in time order (the stop event included).
    pub events: Vec<Event>,
    /// Right-hand-side evaluations used.
    pub n_rhs: usize,
    /// Integration steps taken.
    pub n_steps: usize,
}

impl Trajectory {
    /// Column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.values.as_slice())
    }

    /// Column by name; panics with the name if it does not exist (for tests and tools that
    /// build the name themselves).
    pub fn get(&self, name: &str) -> &[f64] {
        self.column(name)
            .unwrap_or_else(|| panic!("no column `{name}` in the trajectory"))
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first recorded value that is not finite: its column's name and the time.
    pub fn first_non_finite(&self) -> Option<(&str, f64)> {
        let time = &self.columns.first()?.values;
        let (k, c) = self
            .columns
            .iter()
            .filter_map(|c| Some((c.values.iter().position(|v| !v.is_finite())?, c)))
            .min_by_key(|(k, _)| *k)?;
        Some((c.name.as_str(), time[k]))
    }

    /// Last value of a column.
    pub fn last(&self, name: &str) -> f64 {
        *self.get(name).last().expect("non-empty trajectory")
    }
}
