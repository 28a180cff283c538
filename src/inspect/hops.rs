//! The `lookup/hops` table: one row per hop of each lookup, and the rows a writer left out
//! because they did not change.

use serde::Serialize;

use super::LookupRow;
use super::columns::Table;
use crate::record::layout::TIMELINE_LOOKUP;

/// One hop of one lookup: a row of the `lookup/hops` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HopRow {
    /// The number of the lookup it belongs to ([`crate::evidence::lookup_number`]).
    pub lookup: i64,
    /// Its number in application order, from 1 at the source end.
    pub hop: i64,
    /// `into_from_from` as the hop was applied.
    pub order: String,
    /// The edge's parent frame.
    pub parent: String,
    /// The edge's child frame.
    pub child: String,
    /// The edge's unit.
    pub unit: Option<String>,
    /// The edge's authority.
    pub authority: Option<String>,
    /// `static` or `dynamic`.
    pub kind: Option<String>,
    /// The edge sample's stamp, ns.
    pub edge_stamp_ns: Option<i64>,
    /// The residual after this hop against the reference, metres (none without one).
    pub residual_m: Option<f64>,
}

/// The rows of one chunk of the `lookup/hops` table, as written.
pub(super) fn rows<'t>(t: &'t Table<'_>) -> impl Iterator<Item = HopRow> + 't {
    (0..t.rows()).map(move |row| HopRow {
        lookup: t
            .i64("lookup", row)
            .or_else(|| t.time(TIMELINE_LOOKUP, row))
            .unwrap_or(0),
        hop: t.i64("hop", row).unwrap_or(0),
        order: t.text("order", row).unwrap_or_default(),
        parent: t.text("parent", row).unwrap_or_default(),
        child: t.text("child", row).unwrap_or_default(),
        unit: t.text("unit", row),
        authority: t.text("authority", row).filter(|a| !a.is_empty()),
        kind: t.text("kind", row),
        edge_stamp_ns: t.i64("edge_stamp_ns", row),
        residual_m: t.f64("residual_m", row).filter(|r| r.is_finite()),
    })
}

/// The most hops a chain is taken to have: a bound on what a damaged count can allocate.
const MAX_HOPS: usize = 4096;

/// One row per hop of each lookup, in lookup order. A writer may write a hop's row only
/// when it first appears in its chain (same kind, target and source) and when it changes;
/// the lookups in between get the chain's last row for that hop. Rows of lookups the
/// table does not hold (a file cut between the two tables) are kept as they are.
pub(super) fn fill_unchanged_hops(lookups: &[LookupRow], rows: Vec<HopRow>) -> Vec<HopRow> {
    use std::collections::{BTreeMap, HashMap};
    let mut by_lookup: BTreeMap<i64, Vec<HopRow>> = BTreeMap::new();
    for row in rows {
        by_lookup.entry(row.lookup).or_default().push(row);
    }
    let mut chains: HashMap<(&str, &str, &str), Vec<Option<HopRow>>> = HashMap::new();
    let mut out = Vec::new();
    for lookup in lookups {
        let key = (
            lookup.kind.as_str(),
            lookup.target.as_str(),
            lookup.source.as_str(),
        );
        let state = chains.entry(key).or_default();
        let n = usize::try_from(lookup.hops).unwrap_or(0).min(MAX_HOPS);
        if n == 0 {
            // A failed lookup has no hops, and the writer keeps the chain's rows through
            // it: so does the reader, or the next lookups would lose their unchanged hops.
            continue;
        }
        state.resize(n, None);
        for row in by_lookup.remove(&lookup.lookup).unwrap_or_default() {
            let slot = row
                .hop
                .checked_sub(1)
                .and_then(|k| usize::try_from(k).ok())
                .and_then(|k| state.get_mut(k));
            match slot {
                Some(slot) => *slot = Some(row),
                // A hop the lookup row does not count: keep it rather than lose it.
                None => out.push(row),
            }
        }
        for row in state.iter().flatten() {
            let mut row = row.clone();
            row.lookup = lookup.lookup;
            out.push(row);
        }
    }
    out.extend(by_lookup.into_values().flatten());
    out.sort_by_key(|h| (h.lookup, h.hop));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lookup(n: i64, hops: i64) -> LookupRow {
        LookupRow {
            lookup: n,
            kind: "lookup".into(),
            target: "odom".into(),
            source: "camera".into(),
            query_ns: n,
            hops,
            final_residual_m: None,
            findings: 0,
            worst: "none".into(),
            error: None,
            recorded_faulty_hop: None,
        }
    }

    fn hop(lookup: i64, hop: i64, residual_m: f64) -> HopRow {
        HopRow {
            lookup,
            hop,
            order: format!("h{hop}"),
            parent: format!("p{hop}"),
            child: format!("c{hop}"),
            unit: None,
            authority: None,
            kind: None,
            edge_stamp_ns: None,
            residual_m: Some(residual_m),
        }
    }

    /// `(lookup, hop, residual)` of each row after filling in the unchanged hops.
    fn filled(lookups: &[LookupRow], rows: Vec<HopRow>) -> Vec<(i64, i64, Option<f64>)> {
        fill_unchanged_hops(lookups, rows)
            .iter()
            .map(|h| (h.lookup, h.hop, h.residual_m))
            .collect()
    }

    #[test]
    fn unchanged_hops_are_carried_to_the_next_lookups() {
        let lookups = [lookup(1, 2), lookup(2, 2), lookup(3, 2), lookup(4, 0)];
        // Lookup 1 writes both hops, lookup 3 only the one that changed; lookup 4 failed.
        let rows = vec![hop(1, 1, 0.0), hop(1, 2, 0.5), hop(3, 2, 0.7)];
        assert_eq!(
            filled(&lookups, rows),
            [
                (1, 1, Some(0.0)),
                (1, 2, Some(0.5)),
                (2, 1, Some(0.0)),
                (2, 2, Some(0.5)),
                (3, 1, Some(0.0)),
                (3, 2, Some(0.7)),
            ]
        );
    }

    #[test]
    fn a_failed_lookup_between_two_keeps_the_chains_unchanged_hops() {
        // Lookup 2 failed (no hops); lookup 3 changed nothing, lookup 4 only hop 2.
        let lookups = [lookup(1, 2), lookup(2, 0), lookup(3, 2), lookup(4, 2)];
        let rows = vec![hop(1, 1, 0.0), hop(1, 2, 0.5), hop(4, 2, 0.7)];
        assert_eq!(
            filled(&lookups, rows),
            [
                (1, 1, Some(0.0)),
                (1, 2, Some(0.5)),
                (3, 1, Some(0.0)),
                (3, 2, Some(0.5)),
                (4, 1, Some(0.0)),
                (4, 2, Some(0.7)),
            ]
        );
    }

    #[test]
    fn a_hop_number_at_the_edge_of_i64_is_kept_not_overflowed() {
        let lookups = [lookup(1, 1)];
        let rows = vec![hop(1, i64::MIN, 0.1)];
        let filled = fill_unchanged_hops(&lookups, rows);
        assert_eq!(filled.len(), 1);
        assert_eq!(filled[0].hop, i64::MIN);
    }

    #[test]
    fn every_row_per_lookup_is_kept_as_is_and_a_huge_count_allocates_nothing() {
        let lookups = [lookup(1, 1), lookup(2, i64::MAX)];
        let rows = vec![hop(1, 1, 0.1), hop(2, 1, 0.2), hop(9, 1, 0.3)];
        let filled = fill_unchanged_hops(&lookups, rows);
        let got: Vec<(i64, Option<f64>)> =
            filled.iter().map(|h| (h.lookup, h.residual_m)).collect();
        assert_eq!(got, [(1, Some(0.1)), (2, Some(0.2)), (9, Some(0.3))]);
    }
}
