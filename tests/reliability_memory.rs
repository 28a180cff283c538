//! Defect 12 of issue 12: every name passed to a lookup was interned for the life of the
//! process, and each tree's table was indexed by the global id, so after 1 M interned
//! names a new 2-frame tree cost 3.9 MiB. This binary counts the allocator's live bytes,
//! so it holds a single test (nothing else allocates meanwhile).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{FrameId, Stamp, Transform};

struct Counting;

static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);

// SAFETY: forwards to the system allocator unchanged and only counts sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE_BYTES.fetch_add(layout.size() as isize, Ordering::SeqCst);
        // SAFETY: the caller's layout is passed through.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BYTES.fetch_sub(layout.size() as isize, Ordering::SeqCst);
        // SAFETY: `ptr` came from `alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE_BYTES.fetch_add(new_size as isize - layout.size() as isize, Ordering::SeqCst);
        // SAFETY: as for `alloc` and `dealloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn live() -> isize {
    LIVE_BYTES.load(Ordering::SeqCst)
}

fn small_tree() -> FrameTree {
    let tree = FrameTree::new();
    tree.set_transform(
        &Transform::builder("odom", "base_link")
            .translation_m([1.0, 0.0, 0.0])
            .stamp(Stamp::from_nanos(1))
            .build()
            .unwrap(),
    )
    .unwrap();
    tree
}

#[test]
fn defect_12_memory_follows_what_trees_hold_not_names_asked_for() {
    let tree = small_tree();
    // Warm up whatever is allocated once (the default tolerances, the interner's table).
    let _ = tree.lookup("warm_up", "odom", LookupTime::Latest);

    // A service that looks up 100,000 names it was sent, none of which exist.
    let before = live();
    for k in 0..100_000 {
        let name = format!("request_{k}");
        assert!(
            tree.lookup(name.as_str(), "odom", LookupTime::Latest)
                .is_err()
        );
        assert!(!tree.can_transform(name.as_str(), "base_link", LookupTime::Latest));
    }
    let grown = live() - before;
    assert!(grown < 4096, "looking up unknown names kept {grown} bytes");
    // None of them was interned: the next interned name takes the next index.
    let first = FrameId::new("probe_first").unwrap().index();
    let second = FrameId::new("probe_second").unwrap().index();
    assert_eq!(second, first + 1);
    assert!(first < 100, "index {first}: lookup names were interned");

    // Many interned names elsewhere in the process do not make a new tree bigger.
    for k in 0..200_000 {
        FrameId::new(&format!("interned_{k}")).unwrap();
    }
    let before = live();
    let another = small_tree();
    let cost = live() - before;
    assert!(cost < 16 * 1024, "a 2-frame tree costs {cost} bytes");
    drop(another);
    let lookup = tree
        .lookup("odom", "base_link", LookupTime::Latest)
        .unwrap();
    assert_eq!(lookup.apply_point([0.0; 3]), [1.0, 0.0, 0.0]);
}
