//! Lookups that wait for another thread's insert ([`super::FrameTree::lookup_wait`]), and
//! the wake-ups writers send them.
//!
//! A waiter waits for one of two things, chosen by the error its last attempt got: a frame
//! or a path that does not exist yet needs a structural change (a new edge, a reparent);
//! missing or too-old data needs any insert. Writers wake only the waiters an insert can
//! help, so a lookup waiting on a frame nobody publishes costs a publisher of samples into
//! existing edges one atomic load per insert, not a wake-up and a retried lookup.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use super::TreeError;

/// What kind of change a writer made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Change {
    /// Samples into edges that already existed.
    Samples,
    /// A frame or an edge appeared or moved (a new edge, a reparent).
    Structure,
}

/// What a waiter needs before its lookup can succeed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Need {
    /// Any insert (data: no data yet, or extrapolation into the future).
    AnyInsert,
    /// A structural change (an unknown frame, no path).
    Structure,
}

impl Need {
    fn of(error: &TreeError) -> Need {
        match error {
            TreeError::UnknownFrame { .. } | TreeError::NoPath { .. } => Need::Structure,
            _ => Need::AnyInsert,
        }
    }
}

/// How many changes of each kind writers announced while someone was waiting.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
struct Generations {
    any_insert: u64,
    structure: u64,
}

impl Generations {
    fn of(&self, need: Need) -> u64 {
        match need {
            Need::AnyInsert => self.any_insert,
            Need::Structure => self.structure,
        }
    }
}

/// The waiters of one tree.
#[derive(Debug, Default)]
pub(crate) struct Waiters {
    waiting_for_any_insert: AtomicUsize,
    waiting_for_structure: AtomicUsize,
    generations: Mutex<Generations>,
    any_insert: Condvar,
    structure: Condvar,
}

impl Waiters {
    fn counter(&self, need: Need) -> &AtomicUsize {
        match need {
            Need::AnyInsert => &self.waiting_for_any_insert,
            Need::Structure => &self.waiting_for_structure,
        }
    }

    fn condvar(&self, need: Need) -> &Condvar {
        match need {
            Need::AnyInsert => &self.any_insert,
            Need::Structure => &self.structure,
        }
    }

    fn generations(&self) -> MutexGuard<'_, Generations> {
        // Nothing panics while holding this lock; a poisoned one still holds two counters.
        self.generations.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Called by a writer after it released the tree's lock.
    pub(crate) fn notify(&self, change: Change) {
        let structural = change == Change::Structure;
        let for_any = self.waiting_for_any_insert.load(Ordering::SeqCst) > 0;
        let for_structure = structural && self.waiting_for_structure.load(Ordering::SeqCst) > 0;
        if !for_any && !for_structure {
            return;
        }
        {
            let mut generations = self.generations();
            generations.any_insert = generations.any_insert.wrapping_add(1);
            if structural {
                generations.structure = generations.structure.wrapping_add(1);
            }
        }
        if for_any {
            self.any_insert.notify_all();
        }
        if for_structure {
            self.structure.notify_all();
        }
    }

    /// Runs `attempt` until it succeeds, fails with an error more data cannot fix, or
    /// `timeout` passes, sleeping between attempts until a writer makes a change that can
    /// help.
    pub(crate) fn wait<T>(
        &self,
        timeout: Duration,
        mut attempt: impl FnMut() -> Result<T, TreeError>,
    ) -> Result<T, TreeError> {
        let started = Instant::now();
        // Registered before the first attempt, so an insert that lands between the attempt
        // and the sleep is announced and not slept through.
        let mut need = Need::AnyInsert;
        self.counter(need).fetch_add(1, Ordering::SeqCst);
        let result = loop {
            let seen = *self.generations();
            let error = match attempt() {
                Ok(found) => break Ok(found),
                Err(e) => e,
            };
            if !error.may_resolve_with_more_data() {
                break Err(error);
            }
            let elapsed = started.elapsed();
            if elapsed >= timeout {
                break Err(TreeError::Timeout {
                    waited_ns: i64::try_from(elapsed.as_nanos()).unwrap_or(i64::MAX),
                    last: Box::new(error),
                });
            }
            let now_needed = Need::of(&error);
            if now_needed != need {
                // Move to the other queue, then try again at once: a change made before
                // the move was announced to the old queue only.
                self.counter(now_needed).fetch_add(1, Ordering::SeqCst);
                self.counter(need).fetch_sub(1, Ordering::SeqCst);
                need = now_needed;
                continue;
            }
            let guard = self.generations();
            if guard.of(need) == seen.of(need) {
                let _ = self
                    .condvar(need)
                    .wait_timeout(guard, timeout - elapsed)
                    .unwrap_or_else(|e| e.into_inner());
            }
        };
        self.counter(need).fetch_sub(1, Ordering::SeqCst);
        result
    }

    /// Waiters now registered, for tests: (waiting for any insert, waiting for structure).
    #[cfg(test)]
    pub(crate) fn registered(&self) -> (usize, usize) {
        (
            self.waiting_for_any_insert.load(Ordering::SeqCst),
            self.waiting_for_structure.load(Ordering::SeqCst),
        )
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    use std::thread;

    use super::*;
    use crate::frame::FrameId;

    /// Spins until `waiters` shows `expected` registrations (bounded, so a bug fails the
    /// test instead of hanging it).
    fn until_registered(waiters: &Waiters, expected: (usize, usize)) {
        let started = Instant::now();
        while waiters.registered() != expected {
            assert!(
                started.elapsed() < Duration::from_secs(10),
                "waiters registered {:?}, expected {expected:?}",
                waiters.registered()
            );
            thread::sleep(Duration::from_millis(1));
        }
    }

    /// Runs a waiter whose attempts fail with `error` until `ready` is set; returns the
    /// thread and its attempt counter.
    fn spawn_waiter(
        waiters: &Arc<Waiters>,
        ready: &Arc<AtomicBool>,
        error: TreeError,
    ) -> (thread::JoinHandle<Result<(), TreeError>>, Arc<AtomicUsize>) {
        let attempts = Arc::new(AtomicUsize::new(0));
        let (w, r, a) = (waiters.clone(), ready.clone(), attempts.clone());
        let handle = thread::spawn(move || {
            w.wait(Duration::from_secs(20), || {
                a.fetch_add(1, Ordering::SeqCst);
                if r.load(Ordering::SeqCst) {
                    Ok(())
                } else {
                    Err(error.clone())
                }
            })
        });
        (handle, attempts)
    }

    #[test]
    fn a_waiter_on_a_missing_frame_sleeps_through_sample_inserts() {
        let waiters = Arc::new(Waiters::default());
        let ready = Arc::new(AtomicBool::new(false));
        let unknown = TreeError::UnknownFrame {
            frame: "gripper".to_owned(),
            suggestions: Vec::new(),
        };
        let (waiter, attempts) = spawn_waiter(&waiters, &ready, unknown);
        until_registered(&waiters, (0, 1));
        // The waiter may still be on its second attempt (the one after it moved queues).
        thread::sleep(Duration::from_millis(50));
        let before = attempts.load(Ordering::SeqCst);
        for _ in 0..1000 {
            waiters.notify(Change::Samples);
        }
        thread::sleep(Duration::from_millis(50));
        let after = attempts.load(Ordering::SeqCst);
        // Each sample insert used to wake the waiter for another attempt; now none does
        // (a spurious wake-up of the condition variable may still cost one).
        assert!(
            after - before <= 1,
            "1000 sample inserts cost {} retries",
            after - before
        );
        ready.store(true, Ordering::SeqCst);
        waiters.notify(Change::Structure);
        assert!(waiter.join().expect("waiter thread").is_ok());
        assert_eq!(waiters.registered(), (0, 0));
    }

    #[test]
    fn a_waiter_for_data_wakes_on_a_sample_insert() {
        let waiters = Arc::new(Waiters::default());
        let ready = Arc::new(AtomicBool::new(false));
        let no_data = TreeError::NoData {
            parent: FrameId::new("odom").expect("valid name"),
            child: FrameId::new("base_link").expect("valid name"),
        };
        let (waiter, _) = spawn_waiter(&waiters, &ready, no_data);
        until_registered(&waiters, (1, 0));
        ready.store(true, Ordering::SeqCst);
        let started = Instant::now();
        waiters.notify(Change::Samples);
        assert!(waiter.join().expect("waiter thread").is_ok());
        // Woken by the insert, not by its 20 s timeout.
        assert!(started.elapsed() < Duration::from_secs(10));
        assert_eq!(waiters.registered(), (0, 0));
    }
}
