//! A diagnosis a recording holds ([`crate::record::log_diagnosis`]): the findings line
//! (static, on `findings`, at the level of its verdict), each top hypothesis's label
//! (`diagnosis/hypotheses/<rank>`: `#RANK parent -> child: mistake (...)`) and the report.

use serde::Serialize;

use super::columns::Table;
use super::logged::severity_of_level;

/// One ranked hypothesis, as its label names it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct HypothesisRow {
    /// Its rank, from 1 (the best).
    pub rank: i64,
    /// The edge's parent frame.
    pub parent: String,
    /// The edge's child frame.
    pub child: String,
    /// The mistake (`inverted_edge`, `unit_x1000`, ...), with a second edge's when the
    /// hypothesis is a pair.
    pub mistake: String,
    /// The label as written.
    pub label: String,
}

/// The diagnosis of a recording.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Default)]
pub struct DiagnosisRow {
    /// `info` (the chain is correct), `warn` (a mistake explains the miss) or `error`
    /// (nothing explains it), from the findings line's level.
    pub severity: String,
    /// The findings line: names the edge and the mistake, or says why there is none.
    pub line: String,
    /// The top hypotheses, best first.
    pub hypotheses: Vec<HypothesisRow>,
    /// The whole diagnosis as markdown.
    pub report: Option<String>,
}

impl DiagnosisRow {
    /// A warning or an error: a diagnosis, explained or not.
    pub fn is_problem(&self) -> bool {
        super::findings::is_problem_severity(&self.severity)
    }

    /// The hypothesis the findings line names (the best one), if the miss is explained.
    pub fn named(&self) -> Option<&HypothesisRow> {
        self.hypotheses
            .first()
            .filter(|h| self.severity == "warn" && self.line.contains(&h.headline()))
    }
}

impl HypothesisRow {
    /// `parent -> child: mistake`, as the findings line names it.
    pub fn headline(&self) -> String {
        format!("{} -> {}: {}", self.parent, self.child, self.mistake)
    }
}

/// The static findings line of a `findings` chunk (the recorder's own lines are on its
/// timelines, never static).
pub(super) fn add_line(t: &Table<'_>, diagnosis: &mut DiagnosisRow) {
    if !t.is_static() {
        return;
    }
    for row in 0..t.rows() {
        if let Some(text) = t.text("TextLog:text", row) {
            diagnosis.severity = t
                .text("TextLog:level", row)
                .map_or("info", |l| severity_of_level(&l))
                .to_owned();
            diagnosis.line = text;
        }
    }
}

/// The `report` document.
pub(super) fn add_report(t: &Table<'_>, diagnosis: &mut DiagnosisRow) {
    for row in 0..t.rows() {
        if let Some(text) = t.text("TextDocument:text", row) {
            diagnosis.report = Some(text);
        }
    }
}

/// A `diagnosis/hypotheses/<rank>` chunk.
pub(super) fn add_hypothesis(rank_part: &str, t: &Table<'_>, diagnosis: &mut DiagnosisRow) {
    let Ok(rank) = rank_part.parse::<i64>() else {
        return;
    };
    for row in 0..t.rows() {
        let Some(label) = t.text("Points3D:labels", row) else {
            continue;
        };
        let Some(hypothesis) = parse_label(rank, &label) else {
            continue;
        };
        diagnosis.hypotheses.retain(|h| h.rank != rank);
        diagnosis.hypotheses.push(hypothesis);
    }
    diagnosis.hypotheses.sort_by_key(|h| h.rank);
}

/// `#RANK parent -> child: mistake (what it misses by)`.
fn parse_label(rank: i64, label: &str) -> Option<HypothesisRow> {
    let rest = label.strip_prefix(&format!("#{rank} "))?;
    let headline = rest.rfind(" (").map_or(rest, |at| &rest[..at]);
    let (edge, mistake) = headline.split_once(": ")?;
    let (parent, child) = edge.split_once(" -> ")?;
    Some(HypothesisRow {
        rank,
        parent: parent.to_owned(),
        child: child.to_owned(),
        mistake: mistake.to_owned(),
        label: label.to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_names_the_edge_and_the_mistake() {
        let h = parse_label(
            1,
            "#1 base_link -> camera_link: inverted_edge (0.0066 m from the true point)",
        )
        .expect("a hypothesis");
        assert_eq!(
            (h.parent.as_str(), h.child.as_str(), h.mistake.as_str()),
            ("base_link", "camera_link", "inverted_edge")
        );
        assert!(parse_label(2, "#1 base_link -> camera_link: inverted_edge (x)").is_none());
        assert!(parse_label(1, "#1 something else").is_none());
    }
}
