//! Keeping a pool's threads awake between the parallel loops of a run.

use std::marker::PhantomData;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long a polling thread that finds no work goes on polling before it returns to rayon's
/// own idling (and sleeps): far longer than the serial parts of a step (tens of µs in a small
/// scene, some ms in a rebuild of the 1 mm drum) and than the host's pauses of a virtual core
/// (which, counted as idle time, would end the polling at random), short enough that a poller
/// started where it holds up a task (see [`KeepAwake`]) stalls the run for about this long.
const IDLE_LIMIT: Duration = Duration::from_millis(20);

/// How long [`KeepAwake::rearm`] waits at most for the pollers it spawned to begin: a sleeping
/// thread's wake-up takes tens of µs, more on a busy host.
const START_WAIT: Duration = Duration::from_millis(1);

/// Keeps the other threads of the current rayon pool polling for work through a run: each one
/// waits for work by polling for it (executing any it finds) instead of going to sleep, until
/// this is dropped or it has found no work for [`IDLE_LIMIT`]; [`KeepAwake::rearm`], called
/// before each step, starts the pollers again once they have all returned. It stays on the
/// thread that made it (it is not `Send`), which is in the pool it polls for.
///
/// A step of a small scene is a few parallel loops of tens of µs each with short serial parts
/// between them. Left to itself, a rayon thread that finds no work sleeps within tens of µs, and
/// the next loop waits for it to be woken, which on a virtual machine takes tens of µs more.
/// Here it polls instead, at the cost of its core while the run is in a serial part: for a pool
/// with a core per thread, such as the one `scree run` and `scree bench` make.
///
/// A poller is a rayon job, and rayon may start it on a thread that is waiting inside a task of
/// the run (a stolen half of a loop, waiting for its other half): the task then cannot finish
/// until the poller returns, and the run may be waiting for that task. So `rearm` waits (up to
/// [`START_WAIT`]) for the pollers to begin before the run makes its next task, and the idle
/// limit bounds the wait where one still begins inside a task (a thread paused past the start
/// wait), since a run that waits makes no new work (the run being the pool's one source of
/// work, as in `scree run` and `scree bench`): without the limit, a run could hang.
///
/// Only where the caller is itself one of the pool's threads (inside `ThreadPool::install`) and
/// the pool has more than one and no more than the machine has cores (where a polling thread
/// would take a core from one at work): elsewhere (the global pool called from outside it, as
/// tests do) it does nothing. Which thread runs which task changes with it, but the results do
/// not depend on that, so polling cannot change them.
pub struct KeepAwake {
    /// The pollers' shared state; `None` where polling does not apply.
    polling: Option<Arc<Polling>>,
    /// Keeps this on the thread that made it (a guard is not `Send`, and is `Sync`).
    on_one_thread: PhantomData<std::sync::MutexGuard<'static, ()>>,
}

/// What the pollers of one [`KeepAwake`] share.
struct Polling {
    /// Set when the run is over.
    done: AtomicBool,
    /// Pollers spawned and not yet returned (count).
    live: AtomicUsize,
    /// Pollers that have begun polling, ever (count).
    started: AtomicUsize,
    /// Threads of the pool (count).
    threads: usize,
    /// How long a poller polls without finding work, s ([`IDLE_LIMIT`] but in tests).
    idle_limit: Duration,
}

impl KeepAwake {
    /// Polling for the current pool, where it applies; start it with [`KeepAwake::rearm`].
    pub fn new() -> Self {
        Self::with_idle_limit(IDLE_LIMIT)
    }

    /// No polling: for a run whose steps hardly use the pool (a GPU run, whose threads would
    /// only take cores from the driver's).
    pub fn off() -> Self {
        Self {
            polling: None,
            on_one_thread: PhantomData,
        }
    }

    /// Whether this polls (where it applies, and not [`KeepAwake::off`]).
    pub fn polls(&self) -> bool {
        self.polling.is_some()
    }

    /// As [`KeepAwake::new`], with pollers that stop after `idle_limit` without work.
    fn with_idle_limit(idle_limit: Duration) -> Self {
        let threads = rayon::current_num_threads();
        let applies = rayon::current_thread_index().is_some()
            && threads >= 2
            && threads <= std::thread::available_parallelism().map_or(1, |c| c.get());
        Self {
            polling: applies.then(|| {
                Arc::new(Polling {
                    done: AtomicBool::new(false),
                    live: AtomicUsize::new(0),
                    started: AtomicUsize::new(0),
                    threads,
                    idle_limit,
                })
            }),
            on_one_thread: PhantomData,
        }
    }

    /// Starts the pool's other threads polling, unless some still are: call it before each step
    /// (a load of an atomic while they poll).
    pub fn rearm(&self) {
        let Some(polling) = &self.polling else {
            return;
        };
        let Some(caller) = rayon::current_thread_index() else {
            return;
        };
        let others = polling.threads - 1;
        if (polling.live)
            .compare_exchange(0, others, Ordering::AcqRel, Ordering::Acquire)
            .is_err()
        {
            return;
        }
        let target = polling.started.load(Ordering::Acquire) + others;
        let spawned = Arc::clone(polling);
        rayon::spawn_broadcast(move |context| {
            // The caller's own copy returns at once: polling there would stop the run.
            if context.index() != caller {
                spawned.started.fetch_add(1, Ordering::AcqRel);
                spawned.poll();
                spawned.live.fetch_sub(1, Ordering::AcqRel);
            }
        });
        // The caller's own copy, now: left queued, it would wait for the next loop that makes
        // this thread wait (a GPU run has none).
        rayon::yield_local();
        // For up to START_WAIT, until they have begun, the run makes no task: a thread can then
        // only take its poller from where it idles, not from inside a task it would hold up.
        let since = Instant::now();
        while polling.started.load(Ordering::Acquire) < target && since.elapsed() < START_WAIT {
            std::hint::spin_loop();
        }
    }
}

impl Default for KeepAwake {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for KeepAwake {
    /// Stops the polling when the run returns or unwinds.
    fn drop(&mut self) {
        if let Some(polling) = &self.polling {
            polling.done.store(true, Ordering::Release);
        }
    }
}

impl Polling {
    /// Executes any work found until the run is over or none has come for the idle limit.
    fn poll(&self) {
        let mut idle_since = Instant::now();
        while !self.done.load(Ordering::Acquire) {
            if rayon::yield_now() == Some(rayon::Yield::Executed) {
                idle_since = Instant::now();
            } else if idle_since.elapsed() > self.idle_limit {
                return;
            } else {
                std::hint::spin_loop();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{IDLE_LIMIT, KeepAwake};
    use rayon::prelude::*;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::mpsc::RecvTimeoutError;
    use std::time::{Duration, Instant};

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a rayon pool")
    }

    /// Runs `body` on a thread of its own and returns its result, failing the test if it panics
    /// or has not returned after `seconds`: a test of polling must not hang the suite.
    fn within<R: Send + 'static>(seconds: u64, body: impl FnOnce() -> R + Send + 'static) -> R {
        let (sender, receiver) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = sender.send(body());
        });
        match receiver.recv_timeout(Duration::from_secs(seconds)) {
            Ok(result) => result,
            Err(RecvTimeoutError::Timeout) => panic!("still running after {seconds} s: a hang"),
            Err(RecvTimeoutError::Disconnected) => panic!("the body panicked"),
        }
    }

    /// `steps` run one after the other with the pollers (stopping after `idle_limit` without
    /// work) rearmed before each, as a run does.
    fn awake_run<R>(
        idle_limit: Duration,
        steps: impl Iterator<Item = impl FnOnce() -> R>,
    ) -> Vec<R> {
        let keep = KeepAwake::with_idle_limit(idle_limit);
        steps
            .map(|step| {
                keep.rearm();
                step()
            })
            .collect()
    }

    /// Whether the machine has the two cores polling needs (else the test has nothing to test,
    /// and says so).
    fn polling_applies() -> bool {
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        if cores < 2 {
            eprintln!("{cores} core: polling does not apply, nothing to test");
        }
        cores >= 2
    }

    /// Runs `body` with polling for a pool of two threads, inside it, under a watchdog of
    /// `seconds`, where the machine has the cores for it.
    fn on_two_polling_threads(seconds: u64, body: impl FnOnce(&KeepAwake) + Send + 'static) {
        if !polling_applies() {
            return;
        }
        within(seconds, || pool(2).install(|| body(&KeepAwake::new())));
    }

    /// Parallel loops inside give what they give outside, on pools of 1 to 3 threads and from
    /// outside any pool.
    #[test]
    fn loops_inside_give_the_same_result() {
        within(60, || {
            let sum = |k: u64| -> u64 {
                (0..100_000u64)
                    .into_par_iter()
                    .map(|x| x * x % (k + 7))
                    .sum()
            };
            let expected: Vec<u64> = (0..50).map(sum).collect();
            let run = || awake_run(IDLE_LIMIT, (0..50).map(|k| move || sum(k)));
            assert_eq!(run(), expected);
            for threads in 1..=3 {
                assert_eq!(pool(threads).install(run), expected, "{threads} threads");
            }
        });
    }

    /// A poller that rayon starts inside a task of the run (here: a stolen half of a join,
    /// yielding) returns after the idle limit, so the task finishes and the run goes on: with
    /// no limit this hangs.
    #[test]
    fn a_poller_started_inside_a_task_lets_it_finish() {
        on_two_polling_threads(30, |keep| {
            let (started, armed) = (AtomicBool::new(false), AtomicBool::new(false));
            rayon::join(
                || {
                    while !started.load(Ordering::SeqCst) {
                        std::hint::spin_loop();
                    }
                    keep.rearm();
                    armed.store(true, Ordering::SeqCst);
                },
                || {
                    started.store(true, Ordering::SeqCst);
                    while !armed.load(Ordering::SeqCst) {
                        std::hint::spin_loop();
                    }
                    // This thread's next job is the poller: it runs on top of this task.
                    assert_eq!(rayon::yield_now(), Some(rayon::Yield::Executed));
                },
            );
        });
    }

    /// Pollers that find no work return within the idle limit, and rearming starts them again.
    #[test]
    fn idle_pollers_return_and_are_rearmed() {
        on_two_polling_threads(60, |keep| {
            let polling = Arc::clone(keep.polling.as_ref().expect("polling applies"));
            for round in 1..=3 {
                keep.rearm();
                let start = Instant::now();
                while polling.started.load(Ordering::SeqCst) < round
                    || polling.live.load(Ordering::SeqCst) > 0
                {
                    assert!(
                        start.elapsed() < Duration::from_secs(10),
                        "round {round}: no poller began, or one still polls after 10 s \
                             without work"
                    );
                    std::thread::sleep(Duration::from_millis(1));
                }
                assert_eq!(polling.started.load(Ordering::SeqCst), round);
            }
        });
    }

    /// Polling that is off starts nothing, in a pool where it would apply.
    #[test]
    fn polling_that_is_off_polls_not() {
        on_two_polling_threads(30, |keep| {
            assert!(keep.polls());
            let off = KeepAwake::off();
            assert!(!off.polls());
            off.rearm();
        });
    }

    /// Runs back to back, each with parallel loops whose stolen tasks wait on tasks of their
    /// own, on a host whose cores another thread wants too, never hang.
    #[test]
    fn back_to_back_runs_never_hang() {
        const RUNS: u64 = 2000;
        // A thread that wants a core too, as on a busy host: the pool's threads are then
        // preempted at any point.
        let busy = Arc::new(AtomicBool::new(true));
        let hog = {
            let busy = Arc::clone(&busy);
            std::thread::spawn(move || {
                while busy.load(Ordering::Relaxed) {
                    std::hint::spin_loop();
                }
            })
        };
        let loop_sum = |k: u64| {
            (0..16u32)
                .into_par_iter()
                .with_max_len(1)
                .map(|x| u64::from(x * x) + k)
                .sum::<u64>()
        };
        let total = std::panic::catch_unwind(|| {
            within(120, move || {
                pool(2).install(|| {
                    (0..RUNS)
                        .map(|k| awake_run(IDLE_LIMIT, std::iter::once(move || loop_sum(k)))[0])
                        .sum::<u64>()
                })
            })
        });
        busy.store(false, Ordering::Relaxed);
        hog.join().expect("the busy thread");
        let expected: u64 = (0..RUNS)
            .map(|k| (0..16u64).map(|x| x * x + k).sum::<u64>())
            .sum();
        assert_eq!(
            total.ok(),
            Some(expected),
            "the runs hung or gave a wrong sum"
        );
    }

    /// Whether every thread of a pool of 2 that ran `body` exits once the pool is dropped: a
    /// thread still polling never would.
    fn threads_exit_after(body: impl FnOnce(&rayon::ThreadPool) + Send) -> bool {
        let exited = Arc::new(AtomicUsize::new(0));
        let counter = Arc::clone(&exited);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .exit_handler(move |_| {
                counter.fetch_add(1, Ordering::SeqCst);
            })
            .build()
            .expect("a rayon pool");
        body(&pool);
        drop(pool);
        let start = Instant::now();
        while exited.load(Ordering::SeqCst) < 2 && start.elapsed() < Duration::from_secs(20) {
            std::thread::sleep(Duration::from_millis(10));
        }
        exited.load(Ordering::SeqCst) == 2
    }

    /// The polling stops when the run returns, and when it unwinds (with pollers that would
    /// otherwise poll for a day).
    #[test]
    fn the_polling_stops_after_the_run() {
        const DAY: Duration = Duration::from_secs(86_400);
        let five = || awake_run(DAY, std::iter::once(|| 5))[0];
        assert!(threads_exit_after(|pool| assert_eq!(pool.install(five), 5)));
        assert!(threads_exit_after(|pool| {
            let unwound = pool.install(|| {
                std::panic::catch_unwind(|| awake_run(DAY, std::iter::once(|| panic!("inside"))))
            });
            assert!(unwound.is_err());
        }));
    }
}
