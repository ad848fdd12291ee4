//! The ranking of a drive's vehicles: one [`Entry`] per vehicle (its drive, or why it could
//! not drive), the order they rank in, their verdicts and limits in words, and the ranking as
//! a text table ([`table`]).

use roadtrain::measure::clearance::Conflict;
use roadtrain::measure::departure::Departure;
use roadtrain::scene::drive::Drive;
use roadtrain::vehicle::Combination;

/// One vehicle's drive, or why it could not drive the path.
pub struct Entry {
    /// Preset name or file as given.
    pub label: String,
    /// The vehicle.
    pub combination: Combination,
    /// The drive, or the reason there is none.
    pub drive: Result<Drive, String>,
}

impl Entry {
    /// Sort key of the ranking: fitting vehicles by their least clearance (largest first),
    /// then those with conflicts by their deepest intrusion (shallowest first), then runs that
    /// did not complete, then vehicles that could not drive.
    pub(crate) fn rank_key(&self) -> (u8, f64) {
        match &self.drive {
            Ok(d) => match (&d.clearances, d.fits()) {
                (Some(c), Some(true)) => {
                    let (t, b) = c.least();
                    (
                        0,
                        -t.unwrap_or(f64::INFINITY).min(b.unwrap_or(f64::INFINITY)),
                    )
                }
                (Some(_), _) if !d.followed_path() => (2, d.departure.map_or(0.0, |x| x.distance)),
                (Some(c), _) => (1, deepest(&c.conflicts).map_or(0.0, |k| k.depth)),
                _ => (3, 0.0),
            },
            Err(_) => (4, 0.0),
        }
    }

    /// The vehicle's largest departure from the drawn path, if it drove forwards to the end.
    pub fn departure(&self) -> Option<Departure> {
        self.drive.as_ref().ok().and_then(|d| d.departure)
    }

    /// What limits the vehicle, in words: its deepest conflict, or its nearest approach;
    /// empty without clearances.
    pub fn limit(&self) -> String {
        let Some(c) = self.drive.as_ref().ok().and_then(|d| d.clearances.as_ref()) else {
            return String::new();
        };
        if let Some(x) = self.departure().filter(|x| !x.followed()) {
            return format!(
                "left the drawn path by {:.2} m at station {:.1} m (t = {:.1} s): it cannot follow it as drawn",
                x.distance, x.station, x.time
            );
        }
        if let Some(k) = deepest(&c.conflicts) {
            return format!(
                "{} {} {:.2} m into {} `{}` at station {:.1} m",
                k.unit,
                k.part,
                k.depth,
                k.kind.name(),
                k.feature,
                k.station
            );
        }
        c.units
            .iter()
            .flat_map(|u| [(&u.unit, &u.tyres), (&u.unit, &u.body)])
            .filter_map(|(unit, n)| n.as_ref().map(|n| (unit, n)))
            .min_by(|a, b| a.1.clearance.total_cmp(&b.1.clearance))
            .map_or(String::new(), |(unit, n)| {
                format!(
                    "{unit} {} {:.2} m from {} `{}` at station {:.1} m",
                    n.part,
                    n.clearance,
                    n.kind.name(),
                    n.feature,
                    n.station
                )
            })
    }

    /// The verdict in a word or two.
    pub fn verdict(&self) -> String {
        match &self.drive {
            Ok(d) => match d.fits() {
                Some(true) => "fits".into(),
                Some(false) if !d.followed_path() => "off the drawn path".into(),
                Some(false) => "conflict".into(),
                None => format!(
                    "did not complete: {} at t = {:.2} s",
                    d.trajectory.stop, d.trajectory.stop_time
                ),
            },
            Err(e) => format!("cannot drive: {e}"),
        }
    }
}

fn deepest(conflicts: &[Conflict]) -> Option<&Conflict> {
    conflicts.iter().max_by(|a, b| a.depth.total_cmp(&b.depth))
}

/// A clearance to the centimetre; a value that rounds to zero is 0.00, not −0.00.
pub(crate) fn metres(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| {
        let s = format!("{v:.2}");
        if s == "-0.00" {
            "0.00".into()
        } else {
            s
        }
    })
}

/// The ranking as a text table: verdict, least tyre and body clearance [m], the largest
/// departure from the drawn path [m], and what limits each vehicle (the nearest approach, the
/// deepest conflict, or where it left the drawn path).
pub fn table(entries: &[Entry]) -> String {
    let mut rows = vec![[
        "rank".to_string(),
        "vehicle".into(),
        "verdict".into(),
        "tyres [m]".into(),
        "body [m]".into(),
        "off path [m]".into(),
        "limited by".into(),
    ]];
    for (i, e) in entries.iter().enumerate() {
        let (tyres, body) = match e.drive.as_ref().ok().and_then(|d| d.clearances.as_ref()) {
            Some(c) => {
                let (t, b) = c.least();
                (metres(t), metres(b))
            }
            None => ("—".into(), "—".into()),
        };
        let limit = e.limit();
        let off = metres(e.departure().map(|x| x.distance));
        rows.push([
            (i + 1).to_string(),
            e.label.clone(),
            e.verdict(),
            tyres,
            body,
            off,
            limit,
        ]);
    }
    let widths: Vec<usize> = (0..7)
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for r in &rows {
        let line: Vec<String> = (0..7)
            .map(|c| format!("{:<w$}", r[c], w = widths[c]))
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
    }
    out
}
