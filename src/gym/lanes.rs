//! Lanes: a batch's own helper threads, which step environments beside the calling thread,
//! and wait for the next step by spinning a little before they sleep.
//!
//! Why not rayon's workers: a rayon worker that finds no work soon sleeps, and the next step
//! wakes it. On the 2-core development VM a wake-up cost tens to hundreds of µs at times,
//! more than a step of 64 environments (about 50 µs), so a parallel step through rayon was
//! often slower than a serial one there (docs/performance.md, sixth round of issue 27). A lane
//! spins for [`SPIN`] after each step, so that the next step, when the caller is quick, finds
//! it awake. A step's work is shared out in chunks that any lane may take (see [`Round`]),
//! so a lane that is slow to wake, or slow, leaves its share to the others instead of making
//! them wait.
//!
//! Each item is stepped alone by the same function whichever lane takes it, so the results
//! do not depend on the lanes: the lanes choose only where the work runs.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::SeqCst};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a lane spins for the next step before it sleeps.
pub(crate) const SPIN: Duration = Duration::from_micros(200);

/// Chunks of a step per lane: the grain of the sharing out.
const CHUNKS_PER_LANE: usize = 8;

/// Items of a chunk at least (when each lane has that many): a chunk costs its lane a few
/// hand-overs of cache lines and two allocations, about a microsecond on the development
/// VM, which a chunk of a few environments' steps (a microsecond each) did not repay.
const MIN_CHUNK: usize = 16;

/// The work of one step: `work(ctx, item)` for each item.
type Work<C, T, R> = fn(&C, &mut T) -> R;

/// Some consecutive items of a step, and their results once done.
struct Chunk<T, R> {
    items: Vec<T>,
    results: Vec<R>,
}

/// One step's work, shared by the lanes. Each lane starts on its own region of chunks, front
/// to back, and then takes chunks from the back of the others' regions, so that no lane
/// waits while work is left, and an environment stays with one thread (and its caches)
/// from step to step unless the lanes' speeds differ.
struct Round<C, T, R> {
    ctx: C,
    work: Work<C, T, R>,
    chunks: Vec<Mutex<Chunk<T, R>>>,
    /// Per lane, the chunks of its region not yet taken.
    regions: Vec<Mutex<Range<usize>>>,
    done: AtomicUsize,
}

impl<C, T, R> Round<C, T, R> {
    fn claim(&self, lane: usize) -> Option<usize> {
        if let Some(k) = lock(&self.regions[lane]).next() {
            return Some(k);
        }
        let l = self.regions.len();
        (1..l).find_map(|d| lock(&self.regions[(lane + d) % l]).next_back())
    }

    fn run(&self, lane: usize) {
        while let Some(k) = self.claim(lane) {
            let mut c = lock(&self.chunks[k]);
            // The results go where the caller made room (allocated and freed on one thread).
            let Chunk { items, results } = &mut *c;
            results.extend(items.iter_mut().map(|t| (self.work)(&self.ctx, t)));
            drop(c);
            self.done.fetch_add(1, SeqCst);
        }
    }
}

/// What the calling thread and a lane share.
struct Shared<C, T, R> {
    /// Bumped by each step handed out.
    round_id: AtomicU64,
    /// The last round the lane took up (for tests and diagnostics).
    served: AtomicU64,
    round: Mutex<Option<Arc<Round<C, T, R>>>>,
    stop: AtomicBool,
    /// The lane is asleep (or about to be) on `bell`.
    asleep: AtomicBool,
    bell: Mutex<()>,
    ring: Condvar,
}

struct Helper<C, T, R> {
    shared: Arc<Shared<C, T, R>>,
    thread: Option<JoinHandle<()>>,
}

/// Helper threads that apply one work function to items (see the module docs).
pub(crate) struct Lanes<C, T, R> {
    work: Work<C, T, R>,
    helpers: Vec<Helper<C, T, R>>,
}

fn lock<X>(m: &Mutex<X>) -> MutexGuard<'_, X> {
    // A lane that panicked leaves its chunk unfinished, which `step` reports; the data behind
    // a poisoned lock is still whole.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl<C, T, R> Lanes<C, T, R>
where
    C: Copy + Send + Sync + 'static,
    T: Send + 'static,
    R: Send + 'static,
{
    /// Lanes that apply `work`; no thread starts before the first step that needs one.
    pub(crate) fn new(work: Work<C, T, R>) -> Self {
        Lanes {
            work,
            helpers: Vec::new(),
        }
    }

    /// `work(ctx, item)` for every item, on up to `lanes` threads (this one and `lanes - 1`
    /// helpers), shared out in chunks (see [`Round`]): a helper that is slow to wake leaves
    /// its share to the others. One lane steps them here, starting no thread. Returns the
    /// items and their results in order.
    pub(crate) fn step(&mut self, ctx: C, mut items: Vec<T>, lanes: usize) -> (Vec<T>, Vec<R>) {
        let n = items.len();
        let lanes = lanes.clamp(1, n.max(1));
        if lanes == 1 {
            // One lane: no chunks and no hand-over, the items stepped here in order.
            let results = items.iter_mut().map(|t| (self.work)(&ctx, t)).collect();
            return (items, results);
        }
        let size = n
            .div_ceil(lanes * CHUNKS_PER_LANE)
            .max(MIN_CHUNK.min(n.div_ceil(lanes)))
            .max(1);
        let mut chunks = Vec::with_capacity(n.div_ceil(size));
        let mut items = items.into_iter();
        loop {
            let part: Vec<T> = items.by_ref().take(size).collect();
            if part.is_empty() {
                break;
            }
            chunks.push(Mutex::new(Chunk {
                results: Vec::with_capacity(part.len()),
                items: part,
            }));
        }
        let m = chunks.len();
        let regions = (0..lanes)
            .map(|l| Mutex::new(l * m / lanes..(l + 1) * m / lanes))
            .collect();
        let round = Arc::new(Round {
            ctx,
            work: self.work,
            chunks,
            regions,
            done: AtomicUsize::new(0),
        });
        while self.helpers.len() < lanes - 1 {
            self.helpers.push(Helper::start(self.helpers.len() + 1));
        }
        for h in &self.helpers[..lanes - 1] {
            h.hand(&round);
        }
        round.run(0);
        let mut k = 0u32;
        while round.done.load(SeqCst) < m {
            std::hint::spin_loop();
            k = k.wrapping_add(1);
            if k.is_multiple_of(1 << 16)
                && self.helpers[..lanes - 1]
                    .iter()
                    .any(|h| h.thread.as_ref().is_none_or(|t| t.is_finished()))
            {
                panic!("a learning batch's lane stopped in the middle of a step (it panicked)");
            }
        }
        let (mut items, mut results) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for c in &round.chunks {
            let mut c = lock(c);
            items.append(&mut c.items);
            results.append(&mut c.results);
        }
        (items, results)
    }
}

impl<C, T, R> Helper<C, T, R>
where
    C: Copy + Send + Sync + 'static,
    T: Send + 'static,
    R: Send + 'static,
{
    /// The helper of lane `lane`.
    fn start(lane: usize) -> Self {
        let shared = Arc::new(Shared {
            round_id: AtomicU64::new(0),
            served: AtomicU64::new(0),
            round: Mutex::new(None),
            stop: AtomicBool::new(false),
            asleep: AtomicBool::new(false),
            bell: Mutex::new(()),
            ring: Condvar::new(),
        });
        let s = shared.clone();
        let thread = std::thread::Builder::new()
            .name("fuzzypilot-lane".into())
            .spawn(move || serve(&s, lane))
            .expect("a lane's thread starts");
        Helper {
            shared,
            thread: Some(thread),
        }
    }

    fn hand(&self, round: &Arc<Round<C, T, R>>) {
        *lock(&self.shared.round) = Some(round.clone());
        self.shared.round_id.fetch_add(1, SeqCst);
        self.ring();
    }

    fn ring(&self) {
        // Sequentially consistent with the lane's own `asleep` then `round_id`: either this
        // sees it asleep and rings, or the lane sees the new round before it sleeps.
        if self.shared.asleep.load(SeqCst) {
            let _g = lock(&self.shared.bell);
            self.shared.ring.notify_one();
        }
    }
}

/// A lane's loop: wait for a round, take its share; until told to stop.
fn serve<C, T, R>(s: &Shared<C, T, R>, lane: usize) {
    let mut served = 0;
    while wait(s, served) {
        let round = {
            let g = lock(&s.round);
            served = s.round_id.load(SeqCst);
            s.served.store(served, SeqCst);
            g.clone()
        };
        if let Some(r) = round {
            r.run(lane);
        }
    }
}

/// Waits for a round after `served`, spinning for [`SPIN`], then asleep on the bell; false
/// when told to stop.
fn wait<C, T, R>(s: &Shared<C, T, R>, served: u64) -> bool {
    let ready = || s.stop.load(SeqCst) || s.round_id.load(SeqCst) != served;
    let t0 = Instant::now();
    let mut k = 0u32;
    while !ready() {
        std::hint::spin_loop();
        k = k.wrapping_add(1);
        if k.is_multiple_of(64) && t0.elapsed() > SPIN {
            let mut g = lock(&s.bell);
            s.asleep.store(true, SeqCst);
            while !ready() {
                g = s.ring.wait(g).unwrap_or_else(|e| e.into_inner());
            }
            s.asleep.store(false, SeqCst);
        }
    }
    !s.stop.load(SeqCst)
}

impl<C, T, R> Drop for Helper<C, T, R> {
    fn drop(&mut self) {
        self.shared.stop.store(true, SeqCst);
        {
            let _g = lock(&self.shared.bell);
            self.shared.ring.notify_one();
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_plus(c: &u64, x: &mut u64) -> u64 {
        *x += 1;
        *x * *x + *c
    }

    #[test]
    fn lanes_give_every_item_its_own_result_in_order_whatever_their_number() {
        let mut lanes = Lanes::new(square_plus);
        for n in [0usize, 1, 2, 3, 7, 64] {
            for k in [1usize, 2, 3, 5] {
                let items: Vec<u64> = (0..n as u64).collect();
                let (items, results) = lanes.step(10, items, k);
                assert_eq!(
                    items,
                    (1..=n as u64).collect::<Vec<_>>(),
                    "n {n}, lanes {k}"
                );
                let want: Vec<u64> = (1..=n as u64).map(|x| x * x + 10).collect();
                assert_eq!(results, want, "n {n}, lanes {k}");
            }
        }
    }

    #[test]
    fn a_lane_asleep_wakes_for_the_next_step() {
        let mut lanes = Lanes::new(square_plus);
        let _ = lanes.step(0, vec![1, 2], 2);
        // Past its spin the helper sleeps on the bell (waited for, however busy the machine).
        let t0 = Instant::now();
        while !lanes.helpers[0].shared.asleep.load(SeqCst) {
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "the lane never slept"
            );
            std::thread::sleep(SPIN);
        }
        let (_, r) = lanes.step(1, vec![3, 4], 2);
        assert_eq!(r, vec![17, 26]);
        // The step rang it awake: it took up the second round (whether or not the caller had
        // done its chunks already).
        while lanes.helpers[0].shared.served.load(SeqCst) != 2 {
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "the lane slept through the step"
            );
            std::thread::sleep(SPIN);
        }
    }
}
