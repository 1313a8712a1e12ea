//! How the CPU backend splits a loop into tasks and runs them on the thread pool.

use std::sync::{Mutex, PoisonError};

/// Items per task of a parallel loop over `len` items: the whole loop as one task below
/// `serial_below` items, where handing half of it to a second thread costs more than it saves,
/// or on a pool of one thread, where a split only costs; else tasks of at most `chunk` items, as
/// many as a multiple of the pool's thread count and of equal size (within one item), so that no
/// thread is left with a short last task's worth of idle time. Only for loops whose items do not
/// depend on where the tasks start: the result must not change with the split.
///
/// The step's loops run the tasks with [`run_tasks`]; other loops hand each task to rayon as an
/// item of its own (`with_max_len(1)` on the chunks): left to itself, rayon splits a loop into as
/// many pieces as there are threads and splits a piece again only when it is stolen, so that on
/// two threads a busy thread keeps a quarter of the loop in one piece no idle thread can take.
pub fn items_per_task(len: usize, serial_below: usize, chunk: usize) -> usize {
    let threads = rayon::current_num_threads().max(1);
    if len < serial_below || threads == 1 {
        return len.max(1);
    }
    let tasks = len.div_ceil(chunk.max(1)).next_multiple_of(threads);
    len.div_ceil(tasks)
}

/// Runs `run(k, task)` for every task `k` of `tasks` on the current rayon pool: each thread
/// first takes the tasks of its own share, in order (thread t of T: the t-th T-th of the list),
/// then what is left of the other shares, from their ends. One task, or a pool of one thread,
/// runs on the calling thread.
///
/// The step's loops over particles and pairs have tasks in slot order, so each range of slots
/// runs on the same thread in every loop of every step, whichever thread starts first: what a
/// thread wrote it reads back from its own core's cache. Left to rayon's splitting, the thread
/// that starts a loop takes tasks from the front until another thread steals the rest, so a
/// thread that wakes late moves the boundary between the two, loop after loop. The stealing at
/// the end keeps a thread that was held up from holding up the others. Which thread runs a task
/// must not change its result. Every thread of the pool takes part, so this is for a loop
/// started by the thread that runs the step, not from within a rayon task beside other long
/// ones (a run of `scree sweep` has a pool of its own).
pub fn run_tasks<T: Send>(tasks: impl IntoIterator<Item = T>, run: impl Fn(usize, T) + Sync) {
    let tasks: Vec<Mutex<Option<T>>> = tasks.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let n = tasks.len();
    if n <= 1 || rayon::current_num_threads() <= 1 {
        for (k, task) in tasks.into_iter().enumerate() {
            if let Some(task) = task.into_inner().unwrap_or_else(PoisonError::into_inner) {
                run(k, task);
            }
        }
        return;
    }
    let take = |k: usize| {
        tasks[k]
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    };
    rayon::broadcast(|ctx| {
        let (t, threads) = (ctx.index(), ctx.num_threads());
        let share = |t: usize| t * n / threads..(t + 1) * n / threads;
        for k in share(t) {
            if let Some(task) = take(k) {
                run(k, task);
            }
        }
        for other in (1..threads).map(|d| (t + d) % threads) {
            for k in share(other).rev() {
                if let Some(task) = take(k) {
                    run(k, task);
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::{items_per_task, run_tasks};
    use std::sync::Mutex;

    /// Task sizes for `len` items on a pool of `threads`: (items per task, tasks).
    fn split(threads: usize, len: usize) -> (usize, usize) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a rayon pool");
        let size = pool.install(|| items_per_task(len, 4096, 1024));
        (size, len.div_ceil(size))
    }

    #[test]
    fn tasks_are_even_and_a_multiple_of_the_threads() {
        assert_eq!(
            items_per_task(1474, 4096, 1024),
            1474,
            "one task below the threshold"
        );
        // The base drum's 6832 particles: seven tasks of 1024 would leave one thread 688 items
        // short; eight of 854 give each of two threads the same.
        assert_eq!(split(2, 6832), (854, 8));
        assert_eq!(split(1, 6832), (6832, 1), "one task on one thread");
        assert_eq!(split(3, 6832), (760, 9));
        for threads in 2..=4 {
            for len in [4096, 5000, 8192, 22_061, 184_608] {
                let (size, tasks) = split(threads, len);
                assert!(size <= 1024, "{len} items: tasks of {size}");
                assert_eq!(
                    tasks % threads,
                    0,
                    "{len} items on {threads} threads: {tasks} tasks"
                );
                assert!(
                    size * tasks - len < tasks,
                    "{len} items: tasks within one item"
                );
            }
        }
    }

    /// Runs `tasks` tasks of `work` each with `run_tasks` on `pool`: per task, how many times it
    /// ran, and the pool thread that ran it.
    fn run_on(
        pool: &rayon::ThreadPool,
        tasks: usize,
        work: std::time::Duration,
    ) -> Vec<(usize, Option<usize>)> {
        let ran = Mutex::new(vec![(0, None); tasks]);
        pool.install(|| {
            run_tasks(0..tasks, |k, item| {
                assert_eq!(k, item, "each task gets its own item");
                std::thread::sleep(work);
                let mut ran = ran.lock().unwrap();
                ran[k].0 += 1;
                ran[k].1 = rayon::current_thread_index();
            })
        });
        ran.into_inner().unwrap()
    }

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a rayon pool")
    }

    #[test]
    fn every_task_runs_once_and_a_thread_keeps_its_share() {
        for (threads, tasks) in [(1, 0), (1, 7), (2, 1), (2, 22), (3, 8), (4, 14)] {
            let ran = run_on(&pool(threads), tasks, std::time::Duration::ZERO);
            assert!(
                ran.iter().all(|r| r.0 == 1),
                "{tasks} tasks on {threads} threads: {ran:?}"
            );
        }
        // Tasks long enough for both threads to be running: each takes its own share first, so
        // the first task of each share runs on the share's thread (a thread that is late has
        // its share taken from the end, not the front).
        let two = pool(2);
        let ran = run_on(&two, 8, std::time::Duration::from_millis(50));
        assert_eq!(ran[0].1, Some(0), "{ran:?}");
        assert_eq!(ran[4].1, Some(1), "{ran:?}");
        assert!(ran.iter().all(|r| r.0 == 1), "{ran:?}");
    }
}
