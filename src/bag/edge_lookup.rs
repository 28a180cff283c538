//! Finds the edge a sample belongs to from its frame names in one hash lookup.
//!
//! A robot's bag names the same few dozen edges millions of times. Looking each name up in
//! the frame table and then the pair in the edge table took three SipHash lookups per
//! sample, a fifth of the audit's time. Publishers send their edges in the same order in
//! every message, so the edge that followed this one last time is tried first (two short
//! comparisons); otherwise one table keyed by both names and the static flag answers with
//! one multiply-rotate hash (seeded per audit, so a crafted bag cannot aim its frame names
//! at one bucket). It only remembers edges: it grows with the edges, not with the bag,
//! like the rest of the audit.

use std::collections::HashMap;
use std::hash::{BuildHasher, Hasher};

/// A known edge: its index in the auditor's edges, and its frames' numbers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct KnownEdge {
    pub(crate) edge: usize,
    pub(crate) parent: u32,
    pub(crate) child: u32,
}

/// One known edge, with the names it is known by and the edge seen after it last time.
#[derive(Debug)]
struct Entry {
    parent: Box<str>,
    child: Box<str>,
    is_static: bool,
    known: KnownEdge,
    /// The entry looked up right after this one, the last time.
    next: Option<usize>,
}

impl Entry {
    fn is(&self, parent: &str, child: &str, is_static: bool) -> bool {
        self.is_static == is_static && *self.parent == *parent && *self.child == *child
    }
}

/// Known edges by (parent, child, static).
#[derive(Debug, Default)]
pub(crate) struct EdgeLookup {
    entries: Vec<Entry>,
    /// Entry numbers by key.
    by_key: HashMap<Vec<u8>, usize, Seeded>,
    /// The key being looked up, kept to reuse its allocation.
    key: Vec<u8>,
    /// The entry of the last lookup.
    last: Option<usize>,
}

impl EdgeLookup {
    /// The key of an edge: the parent's bytes, 0xFF (never in UTF-8, so the split is
    /// unambiguous), the child's bytes, and the static flag.
    fn fill_key(&mut self, parent: &str, child: &str, is_static: bool) {
        self.key.clear();
        self.key.extend_from_slice(parent.as_bytes());
        self.key.push(0xFF);
        self.key.extend_from_slice(child.as_bytes());
        self.key.push(u8::from(is_static));
    }

    /// Notes that `entry` was looked up after the last one.
    fn follow(&mut self, entry: usize) {
        if let Some(last) = self.last.and_then(|last| self.entries.get_mut(last)) {
            last.next = Some(entry);
        }
        self.last = Some(entry);
    }

    /// The edge `parent -> child` (static or not), if it was seen before.
    pub(crate) fn get(&mut self, parent: &str, child: &str, is_static: bool) -> Option<KnownEdge> {
        let predicted = self
            .last
            .and_then(|last| self.entries.get(last))
            .and_then(|last| last.next);
        if let Some(entry) = predicted.and_then(|next| self.entries.get(next))
            && entry.is(parent, child, is_static)
        {
            let known = entry.known;
            self.last = predicted;
            return Some(known);
        }
        self.fill_key(parent, child, is_static);
        let found = self.by_key.get(self.key.as_slice()).copied()?;
        let known = self.entries.get(found)?.known;
        self.follow(found);
        Some(known)
    }

    /// Remembers a new edge.
    pub(crate) fn insert(&mut self, parent: &str, child: &str, is_static: bool, edge: KnownEdge) {
        self.fill_key(parent, child, is_static);
        let entry = self.entries.len();
        self.entries.push(Entry {
            parent: parent.into(),
            child: child.into(),
            is_static,
            known: edge,
            next: None,
        });
        self.by_key.insert(self.key.clone(), entry);
        self.follow(entry);
    }
}

/// Builds [`WordHasher`]s that all start from one random seed.
#[derive(Debug, Clone)]
struct Seeded(u64);

impl Default for Seeded {
    fn default() -> Self {
        Seeded(std::collections::hash_map::RandomState::new().hash_one(0u8))
    }
}

impl BuildHasher for Seeded {
    type Hasher = WordHasher;
    fn build_hasher(&self) -> WordHasher {
        WordHasher(self.0)
    }
}

/// The multiply-rotate hash of rustc's `FxHasher`, eight bytes at a time: a few cycles for
/// a frame name, where SipHash takes tens of nanoseconds.
struct WordHasher(u64);

impl WordHasher {
    const K: u64 = 0x517c_c1b7_2722_0a95;

    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(Self::K);
    }
}

impl Hasher for WordHasher {
    fn write(&mut self, bytes: &[u8]) {
        let mut words = bytes.chunks_exact(8);
        for word in &mut words {
            let mut buffer = [0u8; 8];
            buffer.copy_from_slice(word);
            self.add(u64::from_le_bytes(buffer));
        }
        let rest = words.remainder();
        if !rest.is_empty() {
            let mut buffer = [0u8; 8];
            buffer[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(buffer));
        }
    }

    fn write_usize(&mut self, n: usize) {
        self.add(n as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edge_is_found_by_both_names_and_the_static_flag_only() {
        let mut lookup = EdgeLookup::default();
        let known = KnownEdge {
            edge: 3,
            parent: 0,
            child: 1,
        };
        lookup.insert("odom", "base_link", false, known);
        assert_eq!(
            lookup.get("odom", "base_link", false).map(|k| k.edge),
            Some(3)
        );
        assert!(lookup.get("odom", "base_link", true).is_none());
        assert!(lookup.get("base_link", "odom", false).is_none());
        // Where one name ends and the next begins is part of the key.
        assert!(lookup.get("odo", "mbase_link", false).is_none());
        assert!(lookup.get("odombase_link", "", false).is_none());
    }

    #[test]
    fn the_edge_that_followed_last_time_is_tried_first_and_never_taken_for_another() {
        let mut lookup = EdgeLookup::default();
        let names = [
            ("map", "odom"),
            ("odom", "base_link"),
            ("base_link", "laser"),
        ];
        for (edge, (parent, child)) in names.iter().enumerate() {
            let known = KnownEdge {
                edge,
                parent: 2 * edge as u32,
                child: 2 * edge as u32 + 1,
            };
            lookup.insert(parent, child, false, known);
        }
        // The same order again, then another order and a static twin: each finds its own.
        for _ in 0..2 {
            for (edge, (parent, child)) in names.iter().enumerate() {
                assert_eq!(lookup.get(parent, child, false).map(|k| k.edge), Some(edge));
            }
        }
        for (edge, (parent, child)) in names.iter().enumerate().rev() {
            assert_eq!(lookup.get(parent, child, false).map(|k| k.edge), Some(edge));
            assert!(lookup.get(parent, child, true).is_none());
        }
        assert_eq!(
            lookup.get("odom", "base_link", false).map(|k| k.child),
            Some(3)
        );
    }
}
