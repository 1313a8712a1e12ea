//! Keeping a pool's threads awake between the parallel loops of a run.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long a polling thread that finds no work goes on polling before it returns to rayon's
/// own idling (and sleeps): far longer than the serial parts of a step (tens of µs in a small
/// scene, some ms in a rebuild of the 1 mm drum) and than the host's pauses of a virtual core
/// (which, counted as idle time, would end the polling at random), short enough that a poller
/// started where it holds up a task (see [`KeepAwake`]) costs a run no more than this, once.
const IDLE_LIMIT: Duration = Duration::from_millis(20);

/// How long [`KeepAwake::rearm`] waits at most for the pollers it spawned to begin: a sleeping
/// thread's wake-up takes tens of µs, more on a busy host.
const START_WAIT: Duration = Duration::from_millis(1);

/// Keeps the other threads of the current rayon pool polling for work through a run: each one
/// waits for work by polling for it (executing any it finds) instead of going to sleep, until
/// this is dropped or it has found no work for [`IDLE_LIMIT`]; [`KeepAwake::rearm`], called
/// before each step, starts the pollers again once they have all returned.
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
/// limit bounds the wait where one still begins inside a task, since a run that waits makes no
/// new work: without the limit, a run could hang.
///
/// Only where the caller is itself one of the pool's threads (inside `ThreadPool::install`) and
/// the pool has more than one and no more than the machine has cores (where a polling thread
/// would take a core from one at work): elsewhere (the global pool called from outside it, as
/// tests do) it does nothing. The order of the work, and hence every result, is the same either
/// way.
pub struct KeepAwake {
    /// The pollers' shared state; `None` where polling does not apply.
    polling: Option<Arc<Polling>>,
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
}

impl KeepAwake {
    /// Polling for the current pool, where it applies; start it with [`KeepAwake::rearm`].
    pub fn new() -> Self {
        let threads = rayon::current_num_threads();
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        let applies = rayon::current_thread_index().is_some() && threads >= 2 && threads <= cores;
        Self {
            polling: applies.then(|| {
                Arc::new(Polling {
                    done: AtomicBool::new(false),
                    live: AtomicUsize::new(0),
                    started: AtomicUsize::new(0),
                    threads,
                })
            }),
        }
    }

    /// Starts the pool's other threads polling, unless they all still are: call it from the
    /// thread that created this, before each step (a load of an atomic when they poll).
    pub fn rearm(&self) {
        let Some(polling) = &self.polling else {
            return;
        };
        let Some(caller) = rayon::current_thread_index() else {
            return;
        };
        if polling.live.load(Ordering::Acquire) > 0 {
            return;
        }
        let others = polling.threads - 1;
        polling.live.store(others, Ordering::Release);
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
        // Until they have begun, the run makes no task: a thread can then only take its poller
        // from where it idles, not from inside a task it would hold up.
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
    /// Executes any work found until the run is over or none has come for [`IDLE_LIMIT`].
    fn poll(&self) {
        let mut idle_since = Instant::now();
        while !self.done.load(Ordering::Acquire) {
            if rayon::yield_now() == Some(rayon::Yield::Executed) {
                idle_since = Instant::now();
            } else if idle_since.elapsed() > IDLE_LIMIT {
                return;
            } else {
                std::hint::spin_loop();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::KeepAwake;
    use rayon::prelude::*;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::time::{Duration, Instant};

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a rayon pool")
    }

    /// `steps` run one after the other with the pollers rearmed before each, as a run does.
    fn awake_run<R>(steps: impl Iterator<Item = impl FnOnce() -> R>) -> Vec<R> {
        let keep = KeepAwake::new();
        steps
            .map(|step| {
                keep.rearm();
                step()
            })
            .collect()
    }

    /// Whether the machine has the two cores polling needs.
    fn polling_applies() -> bool {
        std::thread::available_parallelism().map_or(1, |c| c.get()) >= 2
    }

    /// Parallel loops inside give what they give outside, on pools of 1 to 3 threads and from
    /// outside any pool.
    #[test]
    fn loops_inside_give_the_same_result() {
        let sum = |k: u64| -> u64 {
            (0..100_000u64)
                .into_par_iter()
                .map(|x| x * x % (k + 7))
                .sum()
        };
        let expected: Vec<u64> = (0..50).map(sum).collect();
        let outside = awake_run((0..50).map(|k| move || sum(k)));
        assert_eq!(outside, expected);
        for threads in 1..=3 {
            let got = pool(threads).install(|| awake_run((0..50).map(|k| move || sum(k))));
            assert_eq!(got, expected, "{threads} threads");
        }
    }

    /// A poller that rayon starts inside a task of the run (here: a stolen half of a join,
    /// yielding) returns after the idle limit, so the task finishes and the run goes on: with
    /// no limit this hangs.
    #[test]
    fn a_poller_started_inside_a_task_lets_it_finish() {
        assert!(polling_applies(), "this test needs two cores");
        let (sender, receiver) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            pool(2).install(|| {
                let keep = KeepAwake::new();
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
                drop(keep);
            });
            let _ = sender.send(());
        });
        assert!(
            receiver.recv_timeout(Duration::from_secs(30)).is_ok(),
            "the task under the poller never finished"
        );
    }

    /// Pollers that find no work return within the idle limit, and rearming starts them again.
    #[test]
    fn idle_pollers_return_and_are_rearmed() {
        assert!(polling_applies(), "this test needs two cores");
        pool(2).install(|| {
            let keep = KeepAwake::new();
            let live = || {
                let polling = keep.polling.as_ref().expect("polling applies");
                polling.live.load(Ordering::SeqCst)
            };
            for _ in 0..3 {
                keep.rearm();
                assert_eq!(live(), 1);
                let start = Instant::now();
                while live() > 0 && start.elapsed() < Duration::from_secs(10) {
                    std::thread::sleep(Duration::from_millis(1));
                }
                assert_eq!(live(), 0, "a poller still polls after 10 s without work");
            }
        });
    }

    /// Runs back to back, each with parallel loops whose stolen tasks wait on tasks of their
    /// own, on a host whose cores are wanted by other threads too, never hang.
    #[test]
    fn back_to_back_runs_never_hang() {
        // Threads that want the cores too, as on a busy host: the pool's threads are then
        // preempted at any point.
        let busy = Arc::new(AtomicBool::new(true));
        let hogs: Vec<_> = (0..2)
            .map(|_| {
                let busy = Arc::clone(&busy);
                std::thread::spawn(move || {
                    while busy.load(Ordering::Relaxed) {
                        std::hint::spin_loop();
                    }
                })
            })
            .collect();
        let loop_sum = |k: u64| {
            (0..16u32)
                .into_par_iter()
                .with_max_len(1)
                .map(|x| u64::from(x * x) + k)
                .sum::<u64>()
        };
        let (sender, receiver) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let total: u64 = pool(2).install(|| {
                (0..5_000u64)
                    .map(|k| awake_run(std::iter::once(move || loop_sum(k)))[0])
                    .sum()
            });
            let _ = sender.send(total);
        });
        let expected: u64 = (0..5_000u64)
            .map(|k| (0..16u64).map(|x| x * x + k).sum::<u64>())
            .sum();
        let got = receiver.recv_timeout(Duration::from_secs(120));
        busy.store(false, Ordering::Relaxed);
        hogs.into_iter()
            .for_each(|h| h.join().expect("a hog thread"));
        assert_eq!(
            got.ok(),
            Some(expected),
            "the runs hung (or gave a wrong sum)"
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

    /// The polling stops when the run returns, and when it unwinds.
    #[test]
    fn the_polling_stops_after_the_run() {
        let five = || awake_run(std::iter::once(|| 5))[0];
        assert!(threads_exit_after(|pool| assert_eq!(pool.install(five), 5)));
        assert!(threads_exit_after(|pool| {
            let unwound = pool.install(|| {
                std::panic::catch_unwind(|| awake_run(std::iter::once(|| panic!("inside"))))
            });
            assert!(unwound.is_err());
        }));
    }
}
