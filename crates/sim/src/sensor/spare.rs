//! Block tables of memories that ended, kept per thread for the next memory of the same size.
//!
//! A memory's table of block slots (4 bytes for each block of 16 x 16 cells: 192 kB on the
//! study's 3.5 km maps of 1 m cells) was allocated zeroed for every flight. The allocator handed it out as fresh
//! pages, so that a flight's start cost about 70 µs of page faults on the development VM,
//! and later writes to those pages faulted again, each flushing the other core's TLB. A
//! learning batch restarts an episode every few steps (docs/performance.md, issue 27,
//! fifteenth round). A memory that ends now clears the few slots it used (one per block it
//! learnt in) and leaves its table here, and the next memory of that size takes it: the same
//! zeroed table, without the allocation.

use std::cell::RefCell;

/// Tables kept per thread at most: a thread flies one flight at a time in the study, and a
/// learning batch ends and starts its episodes one after the other on one thread.
const KEPT: usize = 2;

thread_local! {
    static SPARE: RefCell<Vec<Vec<u32>>> = const { RefCell::new(Vec::new()) };
}

/// A table of `n` zeros: one kept on this thread, or a new one.
pub(super) fn take(n: usize) -> Vec<u32> {
    let kept = SPARE
        .try_with(|s| {
            let mut s = s.borrow_mut();
            let k = s.iter().position(|t| t.len() == n)?;
            Some(s.swap_remove(k))
        })
        .ok()
        .flatten();
    kept.unwrap_or_else(|| vec![0; n])
}

/// Keeps `table`, which must hold only zeros, for a later [`take`] on this thread (dropped
/// when enough are kept, or while the thread ends). The memory's drop gives only tables of
/// a real map, never the empty one of [`super::MemoryMap::empty`].
pub(super) fn give(table: Vec<u32>) {
    debug_assert!(
        table.iter().all(|&s| s == 0),
        "a spare table holds only zeros"
    );
    let _ = SPARE.try_with(|s| {
        let mut s = s.borrow_mut();
        if s.len() < KEPT {
            s.push(table);
        }
    });
}

#[cfg(test)]
pub(super) fn kept(n: usize) -> usize {
    SPARE.with(|s| s.borrow().iter().filter(|t| t.len() == n).count())
}
