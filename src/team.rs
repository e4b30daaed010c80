//! The persistent team of worker threads that runs every fixed-chunk parallel loop of a step.
//!
//! rayon's workers fall asleep within tens of microseconds and wake in 25–50 µs on these VMs, and
//! its work stealing hands a block of particles to whichever thread is free, so each of the
//! several parallel loops of a step paid a wake-up and met its particles in another core's cache:
//! two threads were no faster than one. A team keeps its workers spinning between the loops of a
//! step (they park only after [`SPIN`] without work, i.e. between `advance` calls) and gives worker
//! `t` first the `t`-th contiguous block of the items, so a thread keeps the same particles from
//! stage to stage; a thread done with its block takes the last pieces of a slower one. Items are
//! the fixed chunks of [`crate::chunks`], so no result depends on the thread count or on which
//! thread ran a piece.
//!
//! The thread count is rayon's (`rayon::current_num_threads()`: `--threads` installs a pool), one
//! team per count for the life of the process. A loop started from inside another team loop, or
//! while another OS thread holds the team, runs on the calling thread alone (same results).

use rayon::iter::plumbing::{Producer, ProducerCallback};
use rayon::iter::IndexedParallelIterator;
use std::any::Any;
use std::cell::{Cell, UnsafeCell};
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, OnceLock, TryLockError};
use std::time::{Duration, Instant};

/// How long a worker spins for the next loop before it parks: meant to outlast the serial gaps
/// between the loops of a step, and to end soon after an `advance` call does.
pub const SPIN: Duration = Duration::from_millis(5);

/// The most threads a team has (blocks are stack slots); a larger pool uses this many.
pub const MAX_THREADS: usize = 64;

/// Items per block of a loop over `items` on the current team (the last block may be shorter).
pub fn block_len(items: usize) -> usize {
    items.div_ceil(threads()).max(1)
}

/// The current team's thread count: rayon's, at most [`MAX_THREADS`].
fn threads() -> usize {
    rayon::current_num_threads().clamp(1, MAX_THREADS)
}

/// Calls `op` on every item of `iter`, worker `t` of the current team taking the `t`-th
/// contiguous block of items (and, when done, the last pieces of slower blocks).
pub fn for_each<I, F>(iter: I, op: F)
where
    I: IndexedParallelIterator,
    F: Fn(I::Item) + Sync,
{
    let op = &op;
    fold_blocks(iter, None, &|items: &mut dyn Iterator<Item = I::Item>| items.for_each(op), &mut |()| {});
}

/// [`for_each`] with blocks of about equal total `cost(item index)` instead of equal item
/// counts: for loops whose work per chunk varies across the particles (a bed's dense bottom
/// under its freeboard). Blocks stay contiguous; no result depends on where they end.
pub fn for_each_by_cost<I, F>(iter: I, cost: &(dyn Fn(usize) -> usize + Sync), op: F)
where
    I: IndexedParallelIterator,
    F: Fn(I::Item) + Sync,
{
    let op = &op;
    fold_blocks(iter, Some(cost), &|items: &mut dyn Iterator<Item = I::Item>| items.for_each(op), &mut |()| {});
}

/// Collects the items of `iter` into `out` in order (its allocation kept: no allocation per
/// step once it has grown).
pub fn collect_into<I, T>(iter: I, out: &mut Vec<T>)
where
    I: IndexedParallelIterator<Item = T>,
    T: Send + Default,
{
    collect_into_by_cost(iter, None, out)
}

/// [`collect_into`] with [`for_each_by_cost`]'s blocks (none: equal item counts).
pub fn collect_into_by_cost<I, T>(iter: I, cost: Option<&(dyn Fn(usize) -> usize + Sync)>, out: &mut Vec<T>)
where
    I: IndexedParallelIterator<Item = T>,
    T: Send + Default,
{
    let n = iter.len();
    out.clear();
    out.resize_with(n, T::default);
    let place = |(item, slot): (T, &mut T)| *slot = item;
    fold_blocks(
        iter.zip(out.as_mut_slice()),
        cost,
        &|items: &mut dyn Iterator<Item = _>| items.for_each(place),
        &mut |()| {},
    );
}

/// The reduction of the items of `iter` by `op`, from `identity`: each block folds its items in
/// order and the blocks' results are combined in block order. Only for operations whose result
/// does not depend on the grouping (max, min, integer sums): a float sum belongs in fixed chunks.
pub fn reduce<I, T, F>(iter: I, identity: T, op: F) -> T
where
    I: IndexedParallelIterator<Item = T>,
    T: Send + Sync + Copy,
    F: Fn(T, T) -> T + Sync,
{
    let op = &op;
    let mut acc = identity;
    fold_blocks(iter, None, &|items: &mut dyn Iterator<Item = T>| items.fold(identity, op), &mut |b| acc = op(acc, b));
    acc
}

/// A slice that the blocks of one team loop write at disjoint places: for writes whose places
/// are known disjoint but are not contiguous chunks (a counting sort's scatter).
pub struct Disjoint<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: a `Disjoint` only hands out writes to its slice's places; T: Send lets them happen on
// another thread, and `write`'s contract keeps any two of them at different places.
unsafe impl<T: Send> Sync for Disjoint<'_, T> {}

impl<'a, T> Disjoint<'a, T> {
    pub fn new(slice: &'a mut [T]) -> Self {
        Disjoint { ptr: slice.as_mut_ptr(), len: slice.len(), _slice: std::marker::PhantomData }
    }

    /// Writes `value` at place `i` (checked against the length).
    ///
    /// # Safety
    /// While this `Disjoint` lives, no other call may write place `i` at the same time: the
    /// caller's loop must give each place to one block.
    pub unsafe fn write(&self, i: usize, value: T) {
        assert!(i < self.len, "place {i} of a slice of {}", self.len);
        // SAFETY: in bounds (asserted); the slice is borrowed mutably for 'a, and the caller
        // guarantees no concurrent write to place i (the old value is dropped as by `=`).
        unsafe { *self.ptr.add(i) = value };
    }
}

/// Splits `iter` into one block per thread of the current team, runs `block` on each (worker `t`
/// on block `t`) and hands their results to `gather` in block order.
fn fold_blocks<I, R>(iter: I, cost: Option<&Cost<'_>>, block: &BlockFn<'_, I::Item, R>, gather: &mut dyn FnMut(R))
where
    I: IndexedParallelIterator,
    R: Send,
{
    /// The callback rayon hands the iterator's producer to.
    struct Split<'a, 'b, T, R> {
        len: usize,
        cost: Option<&'a Cost<'b>>,
        block: &'a BlockFn<'b, T, R>,
        gather: &'a mut dyn FnMut(R),
    }
    impl<T, R: Send> ProducerCallback<T> for Split<'_, '_, T, R> {
        type Output = ();
        fn callback<P: Producer<Item = T>>(self, producer: P) {
            run_blocks(producer, self.len, self.cost, self.block, self.gather)
        }
    }
    let len = iter.len();
    if len > 0 {
        iter.with_producer(Split { len, cost, block, gather });
    }
}

/// The cost of the item at an index.
type Cost<'a> = dyn Fn(usize) -> usize + Sync + 'a;

/// What a block runs: its items in order, to one result.
type BlockFn<'a, T, R> = dyn Fn(&mut dyn Iterator<Item = T>) -> R + Sync + 'a;

/// One block's input and result, touched by one worker during a job and by the caller before
/// and after it.
struct Slot<P, R> {
    input: UnsafeCell<Option<P>>,
    output: UnsafeCell<Option<R>>,
    /// Set by the one thread that runs this piece.
    taken: AtomicBool,
}

// SAFETY: during a job a slot is touched only by the thread that set its `taken` flag (a swap:
// one winner); before the job (filling inputs) and after it (taking outputs) only by the caller,
// ordered with the workers by the job's epoch (release/acquire) and its pending count
// (release/acquire). P and R are Send, so moving them to that thread and back is allowed.
unsafe impl<P: Send, R: Send> Sync for Slot<P, R> {}

/// Pieces per block: a thread that finishes its own block takes the last pieces of a slower
/// thread's (the other core was busy, or its particles' cache cold), at this granularity.
const PIECES: usize = 4;

/// [`fold_blocks`] once the items are a producer of `len` items.
fn run_blocks<P, R>(
    producer: P,
    len: usize,
    cost: Option<&Cost<'_>>,
    block: &BlockFn<'_, P::Item, R>,
    gather: &mut dyn FnMut(R),
) where
    P: Producer,
    R: Send,
{
    let serial = |producer: P, gather: &mut dyn FnMut(R)| gather(block(&mut producer.into_iter()));
    let Some(team) = Team::current() else { return serial(producer, gather) };
    let _held = match team.busy.try_lock() {
        Ok(held) => held,
        Err(TryLockError::Poisoned(held)) => held.into_inner(),
        Err(TryLockError::WouldBlock) => return serial(producer, gather),
    };
    let blocks = team.threads;
    let ends = block_ends(len, blocks, cost);
    let slots: [Slot<P, R>; MAX_THREADS * PIECES] = std::array::from_fn(|_| Slot {
        input: UnsafeCell::new(None),
        output: UnsafeCell::new(None),
        taken: AtomicBool::new(false),
    });
    // block b's items in PIECES pieces of near-equal counts, in order
    let mut rest = Some(producer);
    let (mut start, mut at) = (0, 0);
    for (b, &end) in ends[..blocks].iter().enumerate() {
        for k in 0..PIECES {
            let piece_end =
                if b + 1 == blocks && k + 1 == PIECES { len } else { start + (end - start) * (k + 1) / PIECES };
            let (head, tail) = rest.take().expect("a rest").split_at(piece_end - at);
            at = piece_end;
            // SAFETY: no job is running: the caller alone touches the slots (see `Slot`).
            unsafe { *slots[b * PIECES + k].input.get() = Some(head) };
            rest = Some(tail);
        }
        start = end;
    }
    let run_piece = |k: usize| {
        let slot = &slots[k];
        if !slot.taken.swap(true, Ordering::AcqRel) {
            // SAFETY: this thread won the swap: the only one to touch slot k in this job.
            unsafe {
                let input = (*slot.input.get()).take().expect("each piece runs once");
                *slot.output.get() = Some(block(&mut input.into_iter()));
            }
        }
    };
    team.run(&|t| {
        // own pieces front to back, then the others' back to front
        (t * PIECES..(t + 1) * PIECES).for_each(run_piece);
        for v in (1..blocks).map(|d| (t + d) % blocks) {
            (v * PIECES..(v + 1) * PIECES).rev().for_each(run_piece);
        }
    });
    for slot in &slots[..blocks * PIECES] {
        // SAFETY: the job is over (`run` returned): the caller alone touches the slots.
        if let Some(r) = unsafe { (*slot.output.get()).take() } {
            gather(r);
        }
    }
}

/// Where each of `blocks` blocks of `len` items ends: equal counts, or equal shares of `cost`.
fn block_ends(len: usize, blocks: usize, cost: Option<&Cost<'_>>) -> [usize; MAX_THREADS] {
    let mut ends = [len; MAX_THREADS];
    match cost {
        None => {
            let per = len.div_ceil(blocks);
            for (b, e) in ends[..blocks].iter_mut().enumerate() {
                *e = ((b + 1) * per).min(len);
            }
        }
        Some(cost) => {
            let total: usize = (0..len).map(cost).sum::<usize>().max(1);
            let (mut acc, mut b) = (0, 0);
            for i in 0..len {
                acc += cost(i);
                while b + 1 < blocks && acc * blocks >= total * (b + 1) {
                    ends[b] = i + 1;
                    b += 1;
                }
            }
        }
    }
    ends
}

thread_local! {
    /// Whether this thread is running a block of a team loop (a nested loop then runs serially).
    static IN_BLOCK: Cell<bool> = const { Cell::new(false) };
    /// The team this thread used last, to skip the registry's lock.
    static LAST: Cell<Option<&'static Team>> = const { Cell::new(None) };
}

/// One team of `threads` threads: the caller runs block 0, workers 1.. the others.
struct Team {
    threads: usize,
    /// Bumped once per job; workers wait for it to move.
    epoch: AtomicU64,
    /// Workers that have not finished the current job.
    pending: AtomicUsize,
    /// The current job; written only while no worker runs one (see `run`).
    job: UnsafeCell<Option<&'static (dyn Fn(usize) + Sync)>>,
    /// Parked workers' count, and their wake-up.
    parked: Mutex<usize>,
    wake: Condvar,
    /// The first panic of a worker in the current job.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    /// Held by the caller of a job: one caller at a time.
    busy: Mutex<()>,
}

// SAFETY: the only field that is not Sync, `job`, is written by the holder of `busy` only while
// no worker reads it (before the epoch moves, after `pending` reaches 0), and read by workers
// only between those two points.
unsafe impl Sync for Team {}

impl Team {
    /// The team for rayon's current thread count, none for one thread or inside a block.
    fn current() -> Option<&'static Team> {
        if IN_BLOCK.get() {
            return None;
        }
        let threads = threads();
        if threads <= 1 {
            return None;
        }
        if let Some(team) = LAST.get().filter(|t| t.threads == threads) {
            return Some(team);
        }
        static TEAMS: OnceLock<Mutex<Vec<&'static Team>>> = OnceLock::new();
        let mut teams = TEAMS.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
        let team = match teams.iter().find(|t| t.threads == threads) {
            Some(team) => *team,
            None => {
                let team = Team::spawn(threads)?;
                teams.push(team);
                team
            }
        };
        LAST.set(Some(team));
        Some(team)
    }

    /// A new team whose workers live as long as the process (none: the OS refused a thread, and
    /// the loops run serially).
    fn spawn(threads: usize) -> Option<&'static Team> {
        let team: &'static Team = Box::leak(Box::new(Team {
            threads,
            epoch: AtomicU64::new(0),
            pending: AtomicUsize::new(0),
            job: UnsafeCell::new(None),
            parked: Mutex::new(0),
            wake: Condvar::new(),
            panic: Mutex::new(None),
            busy: Mutex::new(()),
        }));
        for t in 1..threads {
            let spawned =
                std::thread::Builder::new().name(format!("polydem-team{threads}-{t}")).spawn(move || team.work(t));
            if spawned.is_err() {
                return None;
            }
        }
        Some(team)
    }

    /// Runs `job(t)` for every t in 0..threads, t = 0 on the calling thread, and returns when all
    /// have finished; a panic in any of them is resumed here.
    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        // SAFETY: the lifetime is erased only for the time workers can read it: this function
        // does not return before every worker has finished the job (`pending` back to 0), and
        // clears it before returning.
        let job_static: &'static (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(job) };
        // SAFETY: no worker runs a job now (the last one ended with `pending` at 0, and the
        // caller holds `busy`), so none reads `job`.
        unsafe { *self.job.get() = Some(job_static) };
        self.pending.store(self.threads - 1, Ordering::Relaxed);
        self.epoch.fetch_add(1, Ordering::Release);
        if *self.parked.lock().unwrap_or_else(|e| e.into_inner()) > 0 {
            self.wake.notify_all();
        }
        IN_BLOCK.set(true);
        let mine = catch_unwind(AssertUnwindSafe(|| job(0)));
        IN_BLOCK.set(false);
        let mut spins = 0u32;
        while self.pending.load(Ordering::Acquire) != 0 {
            spins = spins.wrapping_add(1);
            if spins % 128 == 0 {
                std::thread::yield_now();
            } else {
                std::hint::spin_loop();
            }
        }
        // SAFETY: every worker has finished (`pending` is 0): none reads `job`.
        unsafe { *self.job.get() = None };
        if let Err(p) = mine {
            resume_unwind(p);
        }
        if let Some(p) = self.panic.lock().unwrap_or_else(|e| e.into_inner()).take() {
            resume_unwind(p);
        }
    }

    /// Worker `t`: waits for each job, runs its block, reports it done.
    fn work(&self, t: usize) {
        IN_BLOCK.set(true);
        let mut seen = 0;
        loop {
            seen = self.next_job(seen);
            // SAFETY: the epoch moved (acquire) after the caller wrote `job` (release), and the
            // caller does not touch it again before this worker lowers `pending`.
            let job = unsafe { *self.job.get() }.expect("a job is set while the epoch moves");
            if let Err(p) = catch_unwind(AssertUnwindSafe(|| job(t))) {
                self.panic.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(p);
            }
            self.pending.fetch_sub(1, Ordering::Release);
        }
    }

    /// Waits for the epoch to move past `seen`: spinning for [`SPIN`] (yielding now and then, so
    /// an oversubscribed machine still makes progress), then parked.
    fn next_job(&self, seen: u64) -> u64 {
        let start = Instant::now();
        let mut spins = 0u32;
        loop {
            let e = self.epoch.load(Ordering::Acquire);
            if e != seen {
                return e;
            }
            spins = spins.wrapping_add(1);
            if spins % 128 == 0 {
                if start.elapsed() > SPIN {
                    break;
                }
                std::thread::yield_now();
            } else {
                std::hint::spin_loop();
            }
        }
        let mut parked = self.parked.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            let e = self.epoch.load(Ordering::Acquire);
            if e != seen {
                return e;
            }
            *parked += 1;
            parked = self.wake.wait(parked).unwrap_or_else(|e| e.into_inner());
            *parked -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool").install(f)
    }

    #[test]
    fn every_item_once_in_order_for_any_thread_count() {
        for threads in [1, 2, 3, 7] {
            for n in [0, 1, 2, 5, 1000, 4099] {
                let mut seen = vec![0u32; n];
                in_pool(threads, || for_each(seen.par_iter_mut(), |s| *s += 1));
                assert!(seen.iter().all(|&s| s == 1), "{threads} threads, {n} items");
                let mut out = Vec::new();
                in_pool(threads, || collect_into((0..n).into_par_iter().map(|i| i * 3), &mut out));
                assert_eq!(out, (0..n).map(|i| i * 3).collect::<Vec<_>>());
                let max = in_pool(threads, || reduce((0..n).into_par_iter(), 0, usize::max));
                assert_eq!(max, n.saturating_sub(1));
            }
        }
    }

    /// Which thread ran each of `n` items on a team of `threads`, each item sleeping `ms(i)`.
    fn owners(threads: usize, n: usize, ms: impl Fn(usize) -> u64 + Sync) -> Vec<String> {
        let mut owner = vec![String::new(); n];
        in_pool(threads, || {
            for_each(owner.par_iter_mut().enumerate(), |(i, o)| {
                std::thread::sleep(std::time::Duration::from_millis(ms(i)));
                *o = std::thread::current().name().unwrap_or("caller").to_string()
            })
        });
        owner
    }

    #[test]
    fn blocks_are_contiguous_and_run_on_the_team() {
        // (5 threads: a count no other test uses, so that no other test holds this team.) Five
        // blocks of 13, 13, 13, 13, 12 items of 4 ms: each block's first item is its owner's
        // (a thief takes pieces from a block's end, once its own block is done)
        let owner = owners(5, 64, |_| 4);
        assert_eq!(in_pool(5, || block_len(64)), 13);
        assert_eq!(owner[0], "caller");
        for t in 1..5 {
            assert_eq!(owner[13 * t], format!("polydem-team5-{t}"), "{owner:?}");
        }
    }

    #[test]
    fn a_slow_block_is_finished_by_the_others() {
        // 6 threads (used by no other test), blocks of 10 items; block 5's items take 4 ms, the
        // rest none: the idle threads take block 5's last pieces
        let owner = owners(6, 60, |i| if i >= 50 { 4 } else { 0 });
        assert_ne!(owner[59], "polydem-team6-5", "{owner:?}");
    }

    #[test]
    fn cost_blocks_split_the_cost_evenly() {
        // items 0..7 cost 1 and items 8..10 cost 10 (38 in all): the first of two blocks ends
        // where its cost first reaches half, after item 9 (28)
        let cost = |i: usize| if i < 8 { 1 } else { 10 };
        assert_eq!(block_ends(11, 2, Some(&cost))[..2], [10, 11]);
        assert_eq!(block_ends(11, 3, None)[..3], [4, 8, 11]);
        assert_eq!(block_ends(2, 3, Some(&cost))[..3], [1, 2, 2]);
        let mut seen = vec![0u32; 11];
        in_pool(2, || for_each_by_cost(seen.par_iter_mut(), &cost, |s| *s += 1));
        assert!(seen.iter().all(|&s| s == 1));
    }

    #[test]
    fn nested_loops_run_serially_and_panics_reach_the_caller() {
        let mut outer = vec![0usize; 8];
        in_pool(2, || {
            for_each(outer.par_iter_mut().enumerate(), |(i, o)| {
                *o = reduce((0..i + 1).into_par_iter(), 0, |a, b| a + b);
            })
        });
        assert_eq!(outer, (0..8).map(|i| i * (i + 1) / 2).collect::<Vec<_>>());
        let caught = std::panic::catch_unwind(|| {
            in_pool(2, || for_each((0..100).into_par_iter(), |i| assert!(i != 99, "item 99")))
        });
        assert!(caught.is_err());
        // the team still works after a panic
        let max = in_pool(2, || reduce((0..100).into_par_iter(), 0, usize::max));
        assert_eq!(max, 99);
    }
}
