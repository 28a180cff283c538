//! Replaying a tree lookup: the tree it saw rebuilt from its exact samples, asked the
//! same question.

use std::sync::Arc;

use crate::evidence::LookupEvidence;
use crate::frame::{FrameId, Stamp};
use crate::observe::TimeTravel;
use crate::record::RecorderOptions;
use crate::record::replayed::{self, ReplayedLookup};
use crate::tree::{FrameTree, LookupTime, LookupTrace, TreeError};

use super::rebuild;

/// Why a lookup cannot be replayed, as text for [`Skipped::reason`].
fn frame(name: &str) -> Result<FrameId, String> {
    FrameId::new(name).map_err(|e| e.to_string())
}

fn traced(tree: &FrameTree, lookup: &LookupEvidence) -> Result<LookupTrace, String> {
    let query = &lookup.query;
    let at: LookupTime = query.time.into();
    let Some(travel) = &query.time_travel else {
        return tree
            .lookup_traced(query.target.as_str(), query.source.as_str(), at)
            .map_err(|e| e.to_string());
    };
    tree.lookup_at_times_traced(
        query.target.as_str(),
        at,
        query.source.as_str(),
        LookupTime::from(travel.source_time),
        travel.fixed.as_str(),
    )
    .map_err(|e| e.to_string())
}

fn why_not(e: TreeError) -> String {
    format!("its edges cannot be rebuilt: {e}")
}

/// One lookup, replayed: its record for the recorder and its evidence.
pub(super) fn replay_one(
    lookup: &LookupEvidence,
    kind: &'static str,
    options: &RecorderOptions,
    seq: i64,
) -> Result<(replayed::ChainRecord, LookupEvidence), String> {
    if lookup.edges.is_empty() {
        return Err(match &lookup.error {
            Some(error) => format!("it failed ({error}): no edges to rebuild"),
            None => "it used no edges".to_owned(),
        });
    }
    let tree = rebuild::tree_of(lookup).map_err(why_not)?;
    let mut options = options.clone();
    if let Some(output) = &lookup.output {
        options.probe_m = output.probe_in_source_m;
    }
    if options.nominal.is_some() {
        options.nominal = Some(Arc::new(rebuild::nominal_of(lookup).map_err(why_not)?));
    }
    let trace = traced(&tree, lookup)?;
    let query = &lookup.query;
    let (record, evidence) = replayed::replayed_record(
        ReplayedLookup {
            trace: &trace,
            kind,
            target: frame(&query.target)?,
            source: frame(&query.source)?,
            at: query.time.into(),
            time_travel: match &query.time_travel {
                Some(t) => Some(TimeTravel {
                    source_time: t.source_time.into(),
                    fixed: frame(&t.fixed)?,
                }),
                None => None,
            },
            checked_at: query.checked_at_ns.map(Stamp::from_nanos),
            category: lookup.failures.iter().find_map(|f| f.category),
        },
        &options,
        seq,
    );
    Ok((record, evidence))
}
