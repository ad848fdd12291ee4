//! Marks that show where a measure was taken and what the rule requires — dimension lines,
//! required circles, the guide path — computed with the measures so that the pictures of an
//! assessment draw what was measured, not a copy of it.

use crate::chain::Vec2;

/// One mark of a figure, in world metres.
#[derive(Debug, Clone, PartialEq)]
pub enum Mark {
    /// A measured distance from one point to another, with its label ("LSSP 8.12 m").
    Dimension {
        /// Start \[m\].
        from: Vec2,
        /// End \[m\].
        to: Vec2,
        /// What it measures, with its value.
        label: String,
    },
    /// A circle the rule requires or bounds ("EU outer 12.50 m").
    Circle {
        /// Centre \[m\].
        centre: Vec2,
        /// Radius \[m\].
        radius: f64,
        /// What it is.
        label: String,
    },
    /// A path the rule prescribes (the guide path of the PBS turn).
    Path {
        /// Points along it \[m\].
        points: Vec<Vec2>,
        /// What it is.
        label: String,
    },
}

impl Mark {
    /// Its label.
    pub fn label(&self) -> &str {
        match self {
            Mark::Dimension { label, .. }
            | Mark::Circle { label, .. }
            | Mark::Path { label, .. } => label,
        }
    }

    /// The mark moved by `by` \[m\].
    pub fn shifted(&self, by: Vec2) -> Mark {
        let s = |p: Vec2| [p[0] + by[0], p[1] + by[1]];
        match self {
            Mark::Dimension { from, to, label } => Mark::Dimension {
                from: s(*from),
                to: s(*to),
                label: label.clone(),
            },
            Mark::Circle {
                centre,
                radius,
                label,
            } => Mark::Circle {
                centre: s(*centre),
                radius: *radius,
                label: label.clone(),
            },
            Mark::Path { points, label } => Mark::Path {
                points: points.iter().map(|&p| s(p)).collect(),
                label: label.clone(),
            },
        }
    }
}

/// The marks of one manoeuvre's run.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The manoeuvre.
    pub manoeuvre: &'static str,
    /// The point the manoeuvre is laid out from: the start of the turn's arc (the PBS turn),
    /// the circle's centre (the EU ring). Comparisons draw every vehicle with it at the
    /// origin, so their runs share one frame \[m\].
    pub anchor: Vec2,
    /// The marks.
    pub marks: Vec<Mark>,
    /// The region worth a zoomed inset (x from, x to, y from, y to) \[m\]: the PBS corner, the
    /// EU circle.
    pub focus: Option<[f64; 4]>,
}
