//! Lanes: a batch's own helper threads, which step their share of the environments while the
//! calling thread steps the rest, and wait for the next step by spinning a little before they
//! sleep.
//!
//! Why not rayon's workers: a rayon worker that finds no work soon sleeps, and the next step
//! wakes it. On the 2-core development VM a wake-up cost tens to hundreds of µs, more than a
//! step of 64 environments (about 50 µs), so a parallel step through rayon was slower than a
//! serial one there (docs/performance.md, sixth round of issue 27). A lane spins for
//! [`SPIN`] after each step, so that the next step, when the caller is quick, finds it
//! awake; a caller that takes longer between steps finds it asleep and pays the wake-up, and
//! the pacer then steps serially.
//!
//! Each item is stepped alone by the same function whichever lane takes it, so the results
//! do not depend on the lanes: the lanes choose only where the work runs.

use std::sync::atomic::{AtomicBool, AtomicU8, Ordering::SeqCst};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a lane spins for the next step before it sleeps.
pub(crate) const SPIN: Duration = Duration::from_micros(200);

const IDLE: u8 = 0;
const GO: u8 = 1;
const DONE: u8 = 2;
const STOP: u8 = 3;

/// The work of one step: `work(ctx, item)` for each item.
type Work<C, T, R> = fn(&C, &mut T) -> R;

/// What a lane is handed and hands back.
struct Job<C, T, R> {
    ctx: Option<C>,
    items: Vec<T>,
    results: Vec<R>,
}

struct Shared<C, T, R> {
    state: AtomicU8,
    job: Mutex<Job<C, T, R>>,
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
    // A lane that panicked leaves its job unfinished, which `step` reports; the data behind
    // a poisoned lock is still whole.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl<C, T, R> Lanes<C, T, R>
where
    C: Copy + Send + 'static,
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

    /// `work(ctx, item)` for every item, on `lanes` threads (this one and `lanes - 1`
    /// helpers); item `j` goes to lane `j mod lanes`, so that neighbouring items, which are
    /// often alike in cost, are spread. Returns the items and their results in order.
    pub(crate) fn step(&mut self, ctx: C, items: Vec<T>, lanes: usize) -> (Vec<T>, Vec<R>) {
        let lanes = lanes.clamp(1, items.len().max(1));
        let n = items.len();
        let mut parts: Vec<Vec<T>> = (0..lanes)
            .map(|_| Vec::with_capacity(n / lanes + 1))
            .collect();
        for (j, t) in items.into_iter().enumerate() {
            parts[j % lanes].push(t);
        }
        while self.helpers.len() < lanes - 1 {
            self.helpers.push(Helper::start(self.work));
        }
        let mut own = parts.remove(0);
        for (h, part) in self.helpers.iter().zip(parts) {
            h.hand(ctx, part);
        }
        let own_results: Vec<R> = own.iter_mut().map(|t| (self.work)(&ctx, t)).collect();
        let mut lanes_out = vec![(own, own_results)];
        lanes_out.extend(self.helpers[..lanes - 1].iter().map(Helper::collect));
        // Back in order: item j is the (j / lanes)-th of lane j % lanes.
        let mut iters: Vec<_> = lanes_out
            .into_iter()
            .map(|(t, r)| t.into_iter().zip(r))
            .collect();
        let (mut items, mut results) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for j in 0..n {
            let (t, r) = iters[j % lanes]
                .next()
                .expect("every lane hands back what it was given");
            items.push(t);
            results.push(r);
        }
        (items, results)
    }
}

impl<C, T, R> Helper<C, T, R>
where
    C: Copy + Send + 'static,
    T: Send + 'static,
    R: Send + 'static,
{
    fn start(work: Work<C, T, R>) -> Self {
        let shared = Arc::new(Shared {
            state: AtomicU8::new(IDLE),
            job: Mutex::new(Job {
                ctx: None,
                items: Vec::new(),
                results: Vec::new(),
            }),
            asleep: AtomicBool::new(false),
            bell: Mutex::new(()),
            ring: Condvar::new(),
        });
        let s = shared.clone();
        let thread = std::thread::Builder::new()
            .name("fuzzypilot-lane".into())
            .spawn(move || serve(&s, work))
            .expect("a lane's thread starts");
        Helper {
            shared,
            thread: Some(thread),
        }
    }

    fn hand(&self, ctx: C, items: Vec<T>) {
        {
            let mut job = lock(&self.shared.job);
            job.ctx = Some(ctx);
            job.items = items;
        }
        self.signal(GO);
    }

    fn signal(&self, state: u8) {
        self.shared.state.store(state, SeqCst);
        // Sequentially consistent with the lane's own `asleep` then `state`: either this sees
        // it asleep and rings, or the lane sees the new state before it sleeps.
        if self.shared.asleep.load(SeqCst) {
            let _g = lock(&self.shared.bell);
            self.shared.ring.notify_one();
        }
    }

    /// Waits for the lane's results (it is working: a spin, not a sleep).
    fn collect(&self) -> (Vec<T>, Vec<R>) {
        let mut k = 0u32;
        while self.shared.state.load(SeqCst) != DONE {
            std::hint::spin_loop();
            k = k.wrapping_add(1);
            if k.is_multiple_of(1 << 16) && self.thread.as_ref().is_none_or(|t| t.is_finished()) {
                panic!("a learning batch's lane stopped in the middle of a step (it panicked)");
            }
        }
        let mut job = lock(&self.shared.job);
        self.shared.state.store(IDLE, SeqCst);
        (
            std::mem::take(&mut job.items),
            std::mem::take(&mut job.results),
        )
    }
}

/// A lane's loop: wait for a job, do it, hand it back; until told to stop.
fn serve<C: Copy, T, R>(s: &Shared<C, T, R>, work: Work<C, T, R>) {
    loop {
        match wait(s) {
            STOP => return,
            _ => {
                let mut job = lock(&s.job);
                let ctx = job.ctx.expect("a job has its context");
                let mut items = std::mem::take(&mut job.items);
                job.results = items.iter_mut().map(|t| work(&ctx, t)).collect();
                job.items = items;
                drop(job);
                // Not over a STOP that came meanwhile (a batch dropped while its own share of
                // a step panicked): the lane must still see it.
                let _ = s.state.compare_exchange(GO, DONE, SeqCst, SeqCst);
            }
        }
    }
}

/// Waits for `GO` or `STOP`: spinning for [`SPIN`], then asleep on the bell.
fn wait<C, T, R>(s: &Shared<C, T, R>) -> u8 {
    let t0 = Instant::now();
    let mut k = 0u32;
    loop {
        let st = s.state.load(SeqCst);
        if st == GO || st == STOP {
            return st;
        }
        std::hint::spin_loop();
        k = k.wrapping_add(1);
        if k.is_multiple_of(64) && t0.elapsed() > SPIN {
            break;
        }
    }
    let mut g = lock(&s.bell);
    s.asleep.store(true, SeqCst);
    let st = loop {
        let st = s.state.load(SeqCst);
        if st == GO || st == STOP {
            break st;
        }
        g = s.ring.wait(g).unwrap_or_else(|e| e.into_inner());
    };
    s.asleep.store(false, SeqCst);
    st
}

impl<C, T, R> Drop for Helper<C, T, R> {
    fn drop(&mut self) {
        self.shared.state.store(STOP, SeqCst);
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
    }
}
