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

/// A name's 64-bit hash, keyed per table with a random seed so names chosen from outside
/// cannot be crafted to collide in every process. Names up to 16 bytes (nearly all frame
/// names) take one multiply: SipHash costs more than the rest of a two-edge lookup.
#[inline]
fn name_hash(seed: u64, text: &str) -> u64 {
    let bytes = text.as_bytes();
    let len = bytes.len();
    let word = |at: usize| {
        let mut w = [0u8; 8];
        w.copy_from_slice(&bytes[at..at + 8]);
        u64::from_le_bytes(w)
    };
    let half = |at: usize| {
        let mut w = [0u8; 4];
        w.copy_from_slice(&bytes[at..at + 4]);
        u64::from(u32::from_le_bytes(w))
    };
    let start = seed ^ (len as u64).wrapping_mul(MIX);
    // The first and last bytes, overlapping: every byte counts, with no loop.
    let (a, b) = match len {
        0 => (0, 0),
        1..=3 => (
            u64::from(bytes[0]) | u64::from(bytes[len / 2]) << 8,
            u64::from(bytes[len - 1]),
        ),
        4..=7 => (half(0), half(len - 4)),
        8..=16 => (word(0), word(len - 8)),
        _ => {
            let mut state = start;
            let mut at = 0;
            while at + 16 < len {
                state = folded_multiply(word(at) ^ state, word(at + 8) ^ seed.rotate_left(17));
                at += 16;
            }
            return folded_multiply(word(len - 16) ^ state, word(len - 8) ^ seed.rotate_left(31));
        }
    };
    folded_multiply(a ^ start, b ^ seed.rotate_left(31))
}

/// For keys that are already hashes: passes them through.
#[derive(Clone, Copy, Default)]
pub(crate) struct HashedHasher(u64);

impl Hasher for HashedHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = folded_multiply(self.0 ^ u64::from(b), MIX);
        }
    }

    #[inline]
    fn write_u64(&mut self, value: u64) {
        self.0 = value;
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

#[derive(Clone, Copy, Default, Debug)]
pub(crate) struct BuildHashedHasher;

impl BuildHasher for BuildHashedHasher {
    type Hasher = HashedHasher;

    #[inline]
    fn build_hasher(&self) -> HashedHasher {
        HashedHasher(0)
    }
}

/// `a == b`, comparing names up to 16 bytes as two overlapping words instead of calling
/// `memcmp` (a third of the cost of resolving a name otherwise).
#[inline]
fn same_name(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    let len = a.len();
    if len != b.len() {
        return false;
    }
    let word = |bytes: &[u8], at: usize| {
        let mut w = [0u8; 8];
        w.copy_from_slice(&bytes[at..at + 8]);
        u64::from_le_bytes(w)
    };
    let half = |bytes: &[u8], at: usize| {
        let mut w = [0u8; 4];
        w.copy_from_slice(&bytes[at..at + 4]);
        u32::from_le_bytes(w)
    };
    match len {
        0..=3 => a.iter().zip(b).all(|(x, y)| x == y),
        4..=7 => half(a, 0) == half(b, 0) && half(a, len - 4) == half(b, len - 4),
        8..=16 => word(a, 0) == word(b, 0) && word(a, len - 8) == word(b, len - 8),
        _ => a == b,
    }
}

/// `FrameId` -> node by open addressing with linear probing over a power-of-two table at
/// most half full: a multiply, a shift and usually one load, against hashbrown's group
/// probe (this sits on every lookup by id).
#[derive(Debug, Default)]
struct IdTable {
    // (id, node); `EMPTY_ID` marks a free slot (an interner would need 2^32 names, far
    // beyond memory, to hand out that id).
    slots: Vec<(u32, u32)>,
    len: usize,
}

const EMPTY_ID: u32 = u32::MAX;

impl IdTable {
    #[inline]
    fn home(id: u32, mask: usize) -> usize {
        ((u64::from(id).wrapping_mul(MIX)) >> 32) as usize & mask
    }

    #[inline(always)]
    fn get(&self, id: u32) -> Option<u32> {
        let mask = self.slots.len().checked_sub(1)?;
        let mut at = Self::home(id, mask);
        loop {
            let (key, node) = self.slots[at];
            if key == id {
                return Some(node);
            }
            if key == EMPTY_ID {
                return None;
            }
            at = (at + 1) & mask;
        }
    }

    fn insert(&mut self, id: u32, node: u32) {
        if (self.len + 1) * 2 > self.slots.len() {
            let grown = vec![(EMPTY_ID, 0); (self.slots.len() * 2).max(16)];
            let old = std::mem::replace(&mut self.slots, grown);
            self.len = 0;
            for (key, node) in old {
                if key != EMPTY_ID {
                    self.place(key, node);
                }
            }
        }
        self.place(id, node);
    }

    fn place(&mut self, id: u32, node: u32) {
        let mask = self.slots.len() - 1;
        let mut at = Self::home(id, mask);
        loop {
            let (key, _) = self.slots[at];
            if key == id {
                self.slots[at].1 = node;
                return;
            }
            if key == EMPTY_ID {
                self.slots[at] = (id, node);
                self.len += 1;
                return;
            }
            at = (at + 1) & mask;
        }
    }
}

/// Node index by id and by name, and the names in order.
#[derive(Debug)]
pub(crate) struct NameTable {
    by_id: IdTable,
    // Keyed by `name_hash`; the name is kept to confirm a match.
    by_hash: HashMap<u64, (u32, &'static str), BuildHashedHasher>,
    // Names whose hash another name already took (the hash is 64 bits and keyed, so this
    // stays empty unless someone works at it).
    collided: HashMap<&'static str, u32>,
    seed: u64,
    sorted: BTreeSet<&'static str>,
}

impl Default for NameTable {
    fn default() -> Self {
        NameTable {
            by_id: IdTable::default(),
            by_hash: HashMap::default(),
            collided: HashMap::new(),
            // An odd multiplier keeps every bit of the state alive.
            seed: RandomState::new().hash_one(0x5eed_u64) | 1,
            sorted: BTreeSet::new(),
        }
    }
}

impl NameTable {
    /// The node holding the frame `id`, if this tree knows it.
    #[inline(always)]
    pub(crate) fn get_id(&self, id: FrameId) -> Option<u32> {
        self.by_id.get(id.index() as u32)
    }

    /// The node holding `frame`, if this tree knows it.
    #[inline(always)]
    pub(crate) fn get(&self, frame: FrameName<'_>) -> Option<u32> {
        match frame {
            FrameName::Id(id) => self.get_id(id),
            FrameName::Name(name) => {
                if let Some(&(node, stored)) = self.by_hash.get(&name_hash(self.seed, name))
                    && same_name(stored, name)
                {
                    return Some(node);
                }
                if self.collided.is_empty() {
                    None
                } else {
                    self.collided.get(name).copied()
                }
            }
        }
    }

    /// Records that `node` holds `frame` (named `name`, its interned text).
    pub(crate) fn insert(&mut self, frame: FrameId, name: &'static str, node: u32) {
        self.by_id.insert(frame.index() as u32, node);
        match self.by_hash.entry(name_hash(self.seed, name)) {
            std::collections::hash_map::Entry::Vacant(slot) => {
                slot.insert((node, name));
            }
            std::collections::hash_map::Entry::Occupied(_) => {
                self.collided.insert(name, node);
            }
        }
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
    fn the_id_table_finds_what_it_holds_through_growth() {
        let mut table = IdTable::default();
        assert_eq!(table.get(3), None);
        for id in (0..5_000u32).map(|k| k * 7919 % 100_003) {
            table.insert(id, id / 2);
        }
        for id in (0..5_000u32).map(|k| k * 7919 % 100_003) {
            assert_eq!(table.get(id), Some(id / 2));
        }
        assert_eq!(table.get(100_004), None);
        assert!(table.slots.len() >= 2 * table.len);
    }

    #[test]
    fn names_compare_equal_exactly() {
        for n in 0..40 {
            let a = "ab".repeat(n);
            assert!(same_name(&a, &a.clone()));
            for i in 0..a.len() {
                let mut b = a.clone().into_bytes();
                b[i] = b'z';
                assert!(!same_name(&a, std::str::from_utf8(&b).unwrap()), "{a} {i}");
            }
            assert!(!same_name(&a, &(a.clone() + "x")));
        }
    }

    #[test]
    fn names_of_every_length_hash_apart_and_collisions_still_resolve() {
        let names: Vec<String> = (0..40).map(|n| "x".repeat(n) + "y").collect();
        let mut seen = std::collections::HashSet::new();
        for name in &names {
            assert!(seen.insert(name_hash(12345, name)), "{name}");
        }
        // Force a collision: both names must still be found, and a third must not.
        let mut table = NameTable::default();
        let (a, b) = (
            FrameId::new("collide_a").unwrap(),
            FrameId::new("collide_b").unwrap(),
        );
        table.insert(a, "collide_a", 0);
        table
            .by_hash
            .insert(name_hash(table.seed, "collide_b"), (0, "collide_a"));
        table.insert(b, "collide_b", 1);
        assert_eq!(table.get(FrameName::Name("collide_a")), Some(0));
        assert_eq!(table.get(FrameName::Name("collide_b")), Some(1));
        assert_eq!(table.get(FrameName::Name("collide_c")), None);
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
