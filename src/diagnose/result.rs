//! What a diagnosis answers: the ranked hypotheses, each naming an edge and a mistake,
//! serialised exactly as `{"explained": bool, "hypotheses": [...]}`, and a plain-text
//! form for people.

use std::fmt;

use serde::Serialize;

use super::mistake::{Axis, EdgeSide, Mistake};
use crate::frame::{FrameId, Stamp};

/// Which reading of the stored chain a hypothesis takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StoredChain {
    /// The stored edge holds the mistake: undoing it moves the point onto the expected
    /// position.
    HasMistake,
    /// The stored edge is right and the failing program misused it: making the mistake
    /// moves the point onto the observed position.
    Correct,
}

/// A hypothesis's parameters: which reading, and the variant of the mistake. Fields that
/// do not apply are left out of the JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameters {
    /// Whether the stored edge holds the mistake or the program made it.
    pub stored_chain: StoredChain,
    /// The negated axis ([`Mistake::LeftHandedFlip`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// The optical end of the edge ([`Mistake::OpticalAsBody`], [`Mistake::BodyAsOptical`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<EdgeSide>,
    /// How many times too long the stored translation is (the unit mistakes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub translation_scale: Option<f64>,
    /// The stamp the failing program evaluated the edge at ([`Mistake::StaleTimestamp`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stamp_used_ns: Option<i64>,
    /// The stamp it should have used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stamp_right_ns: Option<i64>,
    /// `stamp_right_ns - stamp_used_ns`: how stale the value was (negative: from the future).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stale_by_ns: Option<i64>,
    /// True when the query time is past the edge's data, so the right value was
    /// extrapolated from its two newest samples at constant velocity. With
    /// `stored_chain: correct`, the program used the edge's newest sample
    /// (`stamp_used_ns`) for the query time (`stamp_right_ns`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extrapolated: Option<bool>,
    /// For a pair of mistakes: the second one (on an edge nearer the target).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub together_with: Option<Box<Companion>>,
}

impl Parameters {
    /// Parameters for a reading with no variant.
    pub fn new(stored_chain: StoredChain) -> Parameters {
        Parameters {
            stored_chain,
            axis: None,
            side: None,
            translation_scale: None,
            stamp_used_ns: None,
            stamp_right_ns: None,
            stale_by_ns: None,
            extrapolated: None,
            together_with: None,
        }
    }
}

/// The second mistake of a pair.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Companion {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// The mistake.
    pub mistake: Mistake,
    /// Its parameters (without a further `together_with`).
    pub parameters: Parameters,
}

/// One ranked explanation: an edge, a mistake, and how well undoing it fits the points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hypothesis {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// The mistake.
    pub mistake: Mistake,
    /// Its variant and reading.
    pub parameters: Parameters,
    /// Root mean square, over the known points, of the distance between the observed
    /// and the expected position (metres).
    pub residual_before_m: f64,
    /// The same after the hypothesis is taken into account: the distance left between
    /// the corrected chain's point and the expected one, and between the chain with the
    /// mistake and the observed one (root sum of squares per point, RMS over points).
    pub residual_after_m: f64,
    /// The margin to the next hypothesis in the ranking, in `[0, 1]`:
    /// `1 - (after + f) / (next_after + f)` with `f` a quarter of the tolerance, so two
    /// hypotheses that fit equally well have confidence 0.
    pub confidence: f64,
    /// The ranks (1-based) of the other hypotheses that explain the points exactly as
    /// well: the points cannot tell them apart, so this one's confidence is 0. A rank past
    /// the hypotheses reported names one `top` cut off (a larger `top` shows it). Left out
    /// of the JSON when empty.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub tied_with: Vec<usize>,
    /// The checks ([`crate::check::audit_edge`]) that warn or fail on the stored
    /// value of the edge (or edges) this hypothesis changes; among tied hypotheses, one
    /// with failing checks ranks first. Left out of the JSON when empty.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub edge_findings: Vec<&'static str>,
    /// Where the chain without the mistake puts each known point (target frame, metres).
    #[serde(skip)]
    pub corrected_m: Vec<[f64; 3]>,
    /// Where the chain with the mistake puts each known point (target frame, metres).
    #[serde(skip)]
    pub with_mistake_m: Vec<[f64; 3]>,
    /// The origins of the path's frames (source first, as [`Diagnosis::path`]) in the
    /// target frame, as this hypothesis's chain places them: the corrected chain when the
    /// stored edge holds the mistake, the chain with the mistake when it is right.
    #[serde(skip)]
    pub chain_origins_m: Vec<[f64; 3]>,
}

impl Hypothesis {
    /// Where this hypothesis moves each known point: the corrected chain's point (which
    /// should be the expected one) when the stored edge holds the mistake, or the
    /// mistaken chain's point (which should be the observed one) when it is right.
    pub fn predicted_m(&self) -> &[[f64; 3]] {
        match self.parameters.stored_chain {
            StoredChain::HasMistake => &self.corrected_m,
            StoredChain::Correct => &self.with_mistake_m,
        }
    }
}

impl Hypothesis {
    /// `confidence 0.87`, or `tie with #2` when other hypotheses fit exactly as well
    /// (then the confidence is 0 for all of them, and says nothing about which is right).
    pub fn confidence_text(&self) -> String {
        if self.tied_with.is_empty() {
            return format!("confidence {:.2}", self.confidence);
        }
        let ranks: Vec<String> = self.tied_with.iter().map(|r| format!("#{r}")).collect();
        format!("tie with {}", ranks.join(", "))
    }

    /// `parent -> child: mistake`, with the second edge of a pair.
    pub fn headline(&self) -> String {
        let mut text = format!("{} -> {}: {}", self.parent, self.child, self.mistake);
        if let Some(other) = &self.parameters.together_with {
            text.push_str(&format!(
                " together with {} -> {}: {}",
                other.parent, other.child, other.mistake
            ));
        }
        text
    }
}

/// One known point as the diagnosis used it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointUsed {
    /// The point in the source frame (metres).
    pub source_m: [f64; 3],
    /// Where it really is in the target frame.
    pub expected_m: [f64; 3],
    /// Where the failing program put it (given, or the stored chain's answer).
    pub observed_m: [f64; 3],
    /// Where the stored chain puts it.
    pub stored_m: [f64; 3],
}

/// The answer of [`super::diagnose`]. Serialises as exactly
/// `{"explained": bool, "hypotheses": [...]}`; the other fields are for display and
/// recordings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnosis {
    /// Whether the best hypothesis (or pair) brings every point within the tolerance.
    pub explained: bool,
    /// The hypotheses, best first. Empty when the chain is correct.
    pub hypotheses: Vec<Hypothesis>,
    /// The frame the points are expected in.
    #[serde(skip)]
    pub target: FrameId,
    /// The frame the points are given in.
    #[serde(skip)]
    pub source: FrameId,
    /// The time the chain was evaluated at.
    #[serde(skip)]
    pub query: Stamp,
    /// The points, with where the stored chain and the program put them.
    #[serde(skip)]
    pub points: Vec<PointUsed>,
    /// RMS distance between observed and expected positions (metres).
    #[serde(skip)]
    pub residual_before_m: f64,
    /// The tolerance the points were judged with (metres).
    #[serde(skip)]
    pub tolerance_m: f64,
    /// Edges on the path whose data ends before the query time (they were evaluated at
    /// their newest sample): `(parent, child, newest stamp)`.
    #[serde(skip)]
    pub past_data: Vec<(FrameId, FrameId, Stamp)>,
    /// The frames of the path, from the source to the target.
    #[serde(skip)]
    pub path: Vec<FrameId>,
    /// The origins of those frames in the target frame, as the stored chain places them.
    #[serde(skip)]
    pub stored_origins_m: Vec<[f64; 3]>,
    /// Whether every point landed within the tolerance (then there are no hypotheses).
    #[serde(skip)]
    pub chain_correct: bool,
}

impl Diagnosis {
    /// Whether the chain is correct: every point lands within the tolerance, so there is
    /// nothing to diagnose.
    pub fn chain_is_correct(&self) -> bool {
        self.chain_correct
    }

    /// The best hypothesis, if the points are explained.
    pub fn best(&self) -> Option<&Hypothesis> {
        self.hypotheses.first().filter(|_| self.explained)
    }

    /// Whether `best` leads its tie because the checks fail on its edge and on no tied
    /// partner's (every partner reported, so the claim can be seen to hold).
    fn checks_broke_the_tie(&self, best: &Hypothesis) -> bool {
        !best.tied_with.is_empty()
            && !best.edge_findings.is_empty()
            && best.tied_with.iter().all(|rank| {
                self.hypotheses
                    .get(rank.wrapping_sub(1))
                    .is_some_and(|partner| partner.edge_findings.is_empty())
            })
    }

    /// The findings line: names the edge and the mistake, or says why there is none.
    pub fn findings_line(&self) -> String {
        let before = self.residual_before_m;
        if self.chain_is_correct() {
            return format!(
                "no diagnosis: the chain is correct (points land within {:.4} m, tolerance {:.4} m)",
                before, self.tolerance_m
            );
        }
        match (self.explained, self.hypotheses.first()) {
            (true, Some(best)) => format!(
                "{} explains the {:.3} m miss (residual after {:.4} m, {}{})",
                best.headline(),
                before,
                best.residual_after_m,
                best.confidence_text(),
                if self.checks_broke_the_tie(best) {
                    format!(
                        "; ranked first as its edge's own checks fail: {}",
                        best.edge_findings.join(", ")
                    )
                } else {
                    String::new()
                }
            ),
            _ => format!(
                "not explained: no single mistake (and no pair) brings the points within {:.4} m of the {:.3} m miss",
                self.tolerance_m, before
            ),
        }
    }
}

/// A factor as people write it: `1000`, `39.37`.
fn factor_text(factor: f64) -> String {
    if (factor - factor.round()).abs() < 1e-9 {
        format!("{factor:.0}")
    } else {
        let text = format!("{factor:.2}");
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

/// `translation 39.37 times too long (in to m)`, inch numbers declared as metres, for a
/// stored translation `scale` times too long; a scale below 1 is said as too short.
fn scale_text(scale: f64) -> String {
    let reading = Mistake::ALL.into_iter().find_map(|m| {
        let (written, declared) = m.unit_reading()?;
        let s = m.translation_scale()?;
        ((s - scale).abs() <= 1e-9 * s.max(1.0)).then_some((written, declared))
    });
    let (factor, way) = if scale >= 1.0 {
        (scale, "long")
    } else {
        (1.0 / scale, "short")
    };
    let mut text = format!("translation {} times too {way}", factor_text(factor));
    if let Some((written, declared)) = reading {
        text.push_str(&format!(" ({written} to {declared})"));
    }
    text
}

fn seconds(ns: i64) -> String {
    Stamp::from_nanos(ns).to_string()
}

impl fmt::Display for Parameters {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = vec![match self.stored_chain {
            StoredChain::HasMistake => "the stored edge holds it".to_owned(),
            StoredChain::Correct => "the stored edge is right, the program made it".to_owned(),
        }];
        if let Some(axis) = self.axis {
            parts.push(format!("axis {axis}"));
        }
        if let Some(side) = self.side {
            parts.push(format!("optical end: {side}"));
        }
        if let Some(scale) = self.translation_scale {
            parts.push(scale_text(scale));
        }
        if let (Some(used), Some(right)) = (self.stamp_used_ns, self.stamp_right_ns) {
            parts.push(format!(
                "evaluated at {} instead of {} ({:.3} s stale{})",
                seconds(used),
                seconds(right),
                (right - used) as f64 * 1e-9,
                match (self.extrapolated, self.stored_chain) {
                    (Some(true), StoredChain::Correct) => {
                        "; the query is past the edge's data: the program used its newest sample"
                    }
                    (Some(true), StoredChain::HasMistake) => {
                        "; the query is past the edge's data, right value extrapolated"
                    }
                    _ => "",
                }
            ));
        }
        f.write_str(&parts.join(", "))
    }
}

impl fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "diagnosis of {}_from_{} at {}, {} known point{}",
            self.target,
            self.source,
            self.query,
            self.points.len(),
            if self.points.len() == 1 { "" } else { "s" }
        )?;
        writeln!(f, "{}", self.findings_line())?;
        for (parent, child, newest) in &self.past_data {
            writeln!(
                f,
                "note: {parent} -> {child} has no data after {newest}; the query time is past it"
            )?;
        }
        if !self.hypotheses.is_empty() && !self.explained {
            writeln!(f, "closest hypotheses (none fits):")?;
        }
        for (rank, h) in self.hypotheses.iter().enumerate() {
            writeln!(
                f,
                "{:>3}. {}  residual {:.4} m -> {:.4} m  {}",
                rank + 1,
                h.headline(),
                h.residual_before_m,
                h.residual_after_m,
                h.confidence_text()
            )?;
            writeln!(f, "     {}", h.parameters)?;
            if !h.edge_findings.is_empty() {
                writeln!(
                    f,
                    "     the edge's own checks fail: {}",
                    h.edge_findings.join(", ")
                )?;
            }
            if let Some(other) = &h.parameters.together_with {
                writeln!(f, "     second edge: {}", other.parameters)?;
            }
        }
        Ok(())
    }
}
