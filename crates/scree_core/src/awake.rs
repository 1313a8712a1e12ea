//! Keeping a pool's threads awake between the parallel loops of a run.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs `run` with the other threads of the current rayon pool kept awake: each one waits for
/// work by polling for it (executing any it finds) instead of going to sleep, until `run`
/// returns or unwinds.
///
/// A step of a small scene is a few parallel loops of tens of µs each with short serial parts
/// between them. Left to itself, a rayon thread that finds no work sleeps within tens of µs, and
/// the next loop waits for it to be woken, which on a virtual machine takes tens of µs more.
/// Here it polls instead, at the cost of its core while `run` is in a serial part: for a pool
/// with a core per thread, such as the one `scree run` and `scree bench` make.
///
/// Only where the caller is itself one of the pool's threads (inside `ThreadPool::install`) and
/// the pool has more than one and no more than the machine has cores (where a polling thread
/// would take a core from one at work): elsewhere (the global pool called from outside it, as
/// tests do) `run` runs as it is. The order of the work, and hence every result, is the same
/// either way.
pub fn with_pool_awake<R>(run: impl FnOnce() -> R) -> R {
    let (Some(caller), threads) = (rayon::current_thread_index(), rayon::current_num_threads())
    else {
        return run();
    };
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    if threads < 2 || threads > cores {
        return run();
    }
    let done = Arc::new(AtomicBool::new(false));
    let polling = Arc::clone(&done);
    rayon::spawn_broadcast(move |context| {
        // The caller's own copy returns at once: polling there would stop `run`.
        if context.index() == caller {
            return;
        }
        while !polling.load(Ordering::Acquire) {
            if rayon::yield_now() != Some(rayon::Yield::Executed) {
                std::hint::spin_loop();
            }
        }
    });
    /// Stops the polling when `run` returns or unwinds.
    struct Stop(Arc<AtomicBool>);
    impl Drop for Stop {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
    let _stop = Stop(done);
    run()
}

#[cfg(test)]
mod tests {
    use super::with_pool_awake;
    use rayon::prelude::*;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::{Duration, Instant};

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a rayon pool")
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
        let outside = with_pool_awake(|| (0..50).map(sum).collect::<Vec<u64>>());
        assert_eq!(outside, expected);
        for threads in 1..=3 {
            let got: Vec<u64> =
                pool(threads).install(|| with_pool_awake(|| (0..50).map(sum).collect()));
            assert_eq!(got, expected, "{threads} threads");
        }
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
        assert!(threads_exit_after(|pool| {
            assert_eq!(pool.install(|| with_pool_awake(|| 5)), 5);
        }));
        assert!(threads_exit_after(|pool| {
            let unwound =
                pool.install(|| std::panic::catch_unwind(|| with_pool_awake(|| panic!("inside"))));
            assert!(unwound.is_err());
        }));
    }
}
