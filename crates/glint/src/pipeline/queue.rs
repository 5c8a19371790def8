//! Parallel loops that end without putting a thread to sleep.
//!
//! A rayon parallel iterator ends in joins: a thread that runs out of work
//! before the others waits on a latch, spins a few rounds, then sleeps, and
//! whoever finishes last must wake it (a futex; on a virtual machine an
//! interrupt to another vCPU). On the 2-vCPU machine of docs/performance.md
//! that wake-up took about 0.1 ms at the end of each frame's tile stage,
//! whose frames take 2 to 3 ms.
//!
//! [`for_each_claimed`] gives each thread a share of the items instead,
//! claimed one at a time from a counter of the share's own; a thread done
//! with its share claims from the others', and a thread that finds nothing
//! left spins until the items in flight are done. An item is claimed only
//! by a thread that runs it at once, and the work given here never waits
//! on other rayon work, so the wait lasts at most as long as one item
//! (after `SPINS_BEFORE_YIELDING` rounds the waiting thread yields its
//! core each round rather than spinning).

use std::sync::atomic::{AtomicUsize, Ordering};

/// Rounds of `spin_loop` before a waiting thread starts to yield its core
/// (a `PAUSE` instruction each on x86: microseconds to tens of them,
/// depending on the CPU).
const SPINS_BEFORE_YIELDING: u32 = 1 << 10;

/// `items` shared between threads, each index handed to one of them.
struct ClaimedSlice<T>(*mut T);

// SAFETY: each index of the slice is claimed by exactly one thread (see
// `for_each_claimed`), so sharing the pointer shares no item.
unsafe impl<T: Send> Sync for ClaimedSlice<T> {}

/// Counts an item done when dropped, even when its work panics, so that
/// the spinning threads stop and rayon passes the panic on.
struct Done<'a>(&'a AtomicUsize);

impl Drop for Done<'_> {
    fn drop(&mut self) {
        self.0.fetch_add(1, Ordering::Release);
    }
}

/// The next unclaimed item of one thread's share, on a cache line of its
/// own (the threads claim from their own shares at once).
#[repr(align(64))]
#[derive(Default)]
struct Cursor(AtomicUsize);

/// Run `work` on every item, in parallel on rayon's current pool, each
/// item once. Returns when every item is done. `work` must not wait on
/// other rayon work.
///
/// Each thread owns an equal share of consecutive items (what a thread
/// writes, the next stage often reads on the same core, as with rayon's
/// halving) and claims them in order; a thread done with its share helps
/// with the others', an item at a time, so items of unequal cost balance.
pub fn for_each_claimed<T: Send>(items: &mut [T], work: impl Fn(&mut T) + Sync) {
    let n = items.len();
    let threads = rayon::current_num_threads().min(n);
    if threads <= 1 {
        items.iter_mut().for_each(work);
        return;
    }
    let shared = ClaimedSlice(items.as_mut_ptr());
    let share = |s: usize| (s * n / threads, (s + 1) * n / threads);
    let cursors: Vec<Cursor> = (0..threads).map(|_| Cursor::default()).collect();
    let done = AtomicUsize::new(0);
    let run = |me: usize| {
        for s in (me..threads).chain(0..me) {
            let (start, end) = share(s);
            loop {
                let i = start + cursors[s].0.fetch_add(1, Ordering::Relaxed);
                if i >= end {
                    break;
                }
                let _done = Done(&done);
                let shared = &shared;
                // SAFETY: `fetch_add` gives each index of a share to one
                // thread only, the shares do not overlap, and `items` stays
                // mutably borrowed until every item is done.
                work(unsafe { &mut *shared.0.add(i) });
            }
        }
    };
    rayon::scope(|scope| {
        let run = &run;
        for me in 1..threads {
            scope.spawn(move |_| run(me));
        }
        run(0);
        // A short spin, then yielding: on a machine with more threads than
        // cores (several renderers at once) the thread being waited for may
        // need this core to finish.
        let mut spins = 0u32;
        while done.load(Ordering::Acquire) < n {
            if spins < SPINS_BEFORE_YIELDING {
                spins += 1;
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_once_on_any_pool() {
        for threads in 1..=4 {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            for n in [0, 1, 2, 3, 17, 1000] {
                let mut items: Vec<(usize, u32)> = (0..n).map(|i| (i, 0)).collect();
                pool.install(|| for_each_claimed(&mut items, |(i, hits)| *hits += 1 + (*i as u32 % 3)));
                for (i, hits) in items {
                    assert_eq!(hits, 1 + (i as u32 % 3), "item {i} of {n} on {threads} threads");
                }
            }
        }
    }

    #[test]
    fn a_panic_reaches_the_caller() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let mut items: Vec<usize> = (0..64).collect();
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| for_each_claimed(&mut items, |&mut i| assert_ne!(i, 5, "item 5 fails")))
        }));
        assert!(result.is_err());
    }
}
