//! The tree's own name table: which node holds a frame, found by interned id or by name.
//!
//! Each tree keeps its own maps, sized by the frames it holds, so a lookup by `&str`
//! resolves under the lock the lookup already takes, interns nothing, and memory follows
//! what the tree stores, never the names it was asked about. A sorted set of the names
//! lets an unknown-frame error look at a bounded neighbourhood instead of every name.

use std::collections::{BTreeSet, HashMap};
use std::hash::{BuildHasher, Hasher, RandomState};
use std::ops::Bound;

use crate::frame::{FrameId, FrameName};

/// At most this many frames are compared in full against an unknown name; larger trees
/// offer the sorted neighbours of the name instead.
const FULL_SCAN_FRAMES: usize = 256;

/// Sorted neighbours on each side of an unknown name, in a larger tree.
const NEIGHBOURS: usize = 32;

/// `(a * b)` folded to 64 bits: the mixing step of the hashes below.
#[inline(always)]
fn folded_multiply(a: u64, b: u64) -> u64 {
    let full = u128::from(a) * u128::from(b);
    (full as u64) ^ ((full >> 64) as u64)
}

const MIX: u64 = 0x9e37_79b9_7f4a_7c15;

/// Hashes the dense `u32` behind a [`FrameId`] with one multiply: ids are small and
/// distinct, and the map only needs their bits spread.
#[derive(Clone, Copy, Default)]
pub(crate) struct IdHasher(u64);

impl Hasher for IdHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = folded_multiply(self.0 ^ u64::from(b), MIX);
        }
    }

    #[inline]
    fn write_u32(&mut self, value: u32) {
        self.0 = folded_multiply(u64::from(value) ^ self.0, MIX);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

#[derive(Clone, Copy, Default)]
pub(crate) struct BuildIdHasher;

impl BuildHasher for BuildIdHasher {
    type Hasher = IdHasher;

    #[inline]
    fn build_hasher(&self) -> IdHasher {
        IdHasher(0)
    }
}

/// A fast string hash keyed per table with a random seed, so names chosen from outside
/// cannot be crafted to collide in every process (SipHash costs more than the rest of a
/// two-edge lookup).
#[derive(Clone, Copy)]
pub(crate) struct NameHasher {
    state: u64,
    seed: u64,
}

impl Hasher for NameHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for chunk in &mut chunks {
            let mut word = [0u8; 8];
            word.copy_from_slice(chunk);
            self.state = folded_multiply(self.state ^ u64::from_le_bytes(word), self.seed);
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut word = [0u8; 8];
            word[..rest.len()].copy_from_slice(rest);
            self.state = folded_multiply(
                self.state ^ u64::from_le_bytes(word) ^ ((rest.len() as u64) << 59),
                self.seed,
            );
        }
    }

    #[inline]
    fn write_u8(&mut self, value: u8) {
        self.state = folded_multiply(self.state ^ u64::from(value), self.seed ^ MIX);
    }

    #[inline]
    fn finish(&self) -> u64 {
        folded_multiply(self.state, self.seed ^ MIX)
    }
}

#[derive(Clone, Copy)]
pub(crate) struct BuildNameHasher {
    seed: u64,
}

impl Default for BuildNameHasher {
    fn default() -> Self {
        // An odd multiplier keeps every bit of the state alive.
        BuildNameHasher {
            seed: RandomState::new().hash_one(0x5eed_u64) | 1,
        }
    }
}

impl BuildHasher for BuildNameHasher {
    type Hasher = NameHasher;

    #[inline]
    fn build_hasher(&self) -> NameHasher {
        NameHasher {
            state: self.seed.rotate_left(32),
            seed: self.seed,
        }
    }
}

/// Node index by id and by name, and the names in order.
#[derive(Debug, Default)]
pub(crate) struct NameTable {
    by_id: HashMap<FrameId, u32, BuildIdHasher>,
    by_name: HashMap<&'static str, u32, BuildNameHasher>,
    sorted: BTreeSet<&'static str>,
}

impl std::fmt::Debug for BuildIdHasher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("BuildIdHasher")
    }
}

impl std::fmt::Debug for BuildNameHasher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("BuildNameHasher")
    }
}

impl NameTable {
    /// The node holding `frame`, if this tree knows it.
    #[inline]
    pub(crate) fn get(&self, frame: FrameName<'_>) -> Option<u32> {
        match frame {
            FrameName::Id(id) => self.by_id.get(&id).copied(),
            FrameName::Name(name) => self.by_name.get(name).copied(),
        }
    }

    /// Records that `node` holds `frame` (named `name`, its interned text).
    pub(crate) fn insert(&mut self, frame: FrameId, name: &'static str, node: u32) {
        self.by_id.insert(frame, node);
        self.by_name.insert(name, node);
        self.sorted.insert(name);
    }

    /// The names worth comparing with an unknown `wanted`: all of them in a small tree,
    /// the sorted neighbours in a large one. Pointer copies only, so the caller can drop
    /// the lock before ranking them.
    pub(crate) fn candidates(&self, wanted: &str) -> Vec<&'static str> {
        if self.sorted.len() <= FULL_SCAN_FRAMES {
            return self.sorted.iter().copied().collect();
        }
        let mut near: Vec<&'static str> = self
            .sorted
            .range::<str, _>((Bound::Unbounded, Bound::Excluded(wanted)))
            .rev()
            .take(NEIGHBOURS)
            .copied()
            .collect();
        near.extend(
            self.sorted
                .range::<str, _>((Bound::Included(wanted), Bound::Unbounded))
                .take(NEIGHBOURS),
        );
        near
    }
}

/// Names longer than this (in characters) are compared by containment only: an edit
/// distance on them would cost more than it helps.
const MAX_EDIT_CHARS: usize = 256;

/// The edit distance allowed for a suggestion: a third of the name, at least 2, at most 8.
fn edit_limit(chars: usize) -> usize {
    (chars / 3).clamp(2, 8)
}

/// Up to three known names close to `wanted`, best first: the smallest edit distance
/// within the limit, then names that contain it or that it contains (by how much longer
/// or shorter), then alphabetical.
pub(crate) fn rank_suggestions(wanted: &str, candidates: &[&str]) -> Vec<String> {
    let wanted_chars: Vec<char> = wanted.chars().take(MAX_EDIT_CHARS + 1).collect();
    let editable = wanted_chars.len() <= MAX_EDIT_CHARS;
    let limit = edit_limit(wanted_chars.len());
    let mut scored: Vec<(usize, &str)> = candidates
        .iter()
        .filter_map(|&name| {
            if editable && name.len() <= 4 * MAX_EDIT_CHARS {
                let name_chars: Vec<char> = name.chars().collect();
                if let Some(d) = bounded_edit_distance(&wanted_chars, &name_chars, limit) {
                    return Some((d, name));
                }
            }
            let contains = name.contains(wanted) || wanted.contains(name);
            contains.then(|| (limit + 1 + name.len().abs_diff(wanted.len()), name))
        })
        .collect();
    scored.sort_unstable();
    scored
        .into_iter()
        .take(3)
        .map(|(_, n)| n.to_owned())
        .collect()
}

/// The Levenshtein distance between `a` and `b` if it is at most `limit`: a band of
/// `2 * limit + 1` cells per row, stopped as soon as every cell exceeds the limit.
pub(crate) fn bounded_edit_distance(a: &[char], b: &[char], limit: usize) -> Option<usize> {
    if a.len().abs_diff(b.len()) > limit {
        return None;
    }
    let over = limit + 1;
    let mut previous: Vec<usize> = (0..=b.len()).map(|j| j.min(over)).collect();
    let mut current = vec![over; b.len() + 1];
    for (i, &ca) in a.iter().enumerate() {
        let row = i + 1;
        let low = row.saturating_sub(limit).max(1);
        let high = (row + limit).min(b.len());
        current[low - 1] = if low == 1 { row.min(over) } else { over };
        let mut row_min = current[low - 1];
        for j in low..=high {
            let substitution = previous[j - 1] + usize::from(ca != b[j - 1]);
            let value = substitution
                .min(previous[j] + 1)
                .min(current[j - 1] + 1)
                .min(over);
            current[j] = value;
            row_min = row_min.min(value);
        }
        if high < b.len() {
            current[high + 1] = over;
        }
        if row_min > limit {
            return None;
        }
        std::mem::swap(&mut previous, &mut current);
    }
    let d = previous[b.len()];
    (d <= limit).then_some(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance(a: &str, b: &str, limit: usize) -> Option<usize> {
        let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
        bounded_edit_distance(&a, &b, limit)
    }

    #[test]
    fn the_banded_distance_counts_edits_up_to_its_limit() {
        assert_eq!(distance("base_link", "base_link", 3), Some(0));
        assert_eq!(distance("base_lnk", "base_link", 3), Some(1));
        assert_eq!(distance("", "abc", 3), Some(3));
        assert_eq!(distance("kitten", "sitting", 3), Some(3));
        assert_eq!(distance("kitten", "sitting", 2), None);
        assert_eq!(distance("abcdef", "fedcba", 8), Some(6));
    }

    #[test]
    fn closer_names_rank_first() {
        let names = ["frame_5", "frame_50", "frame_500", "frame_5000"];
        assert_eq!(
            rank_suggestions("frame_5000x", &names),
            ["frame_5000", "frame_500", "frame_50"]
        );
    }
}
