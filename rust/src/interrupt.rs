//! Cooperative cancellation for long calls. The core polls a [`Cancel`] between chunks of
//! work; the binding layer implements it by checking Python's signal handlers, so Ctrl-C
//! stops a simulation or a sweep within a fraction of a second.

use std::sync::atomic::{AtomicBool, Ordering};

/// Something a long computation asks, now and then, whether it should stop.
pub trait Cancel: Sync {
    /// True once the computation should stop (and return [`crate::Error::Interrupted`]).
    fn cancelled(&self) -> bool;
}

/// Never cancels: for Rust callers, tests and benches.
#[derive(Debug, Default, Clone, Copy)]
pub struct Never;

impl Cancel for Never {
    fn cancelled(&self) -> bool {
        false
    }
}

/// A flag another thread can raise.
#[derive(Debug, Default)]
pub struct Flag(AtomicBool);

impl Flag {
    /// A lowered flag.
    pub fn new() -> Self {
        Flag(AtomicBool::new(false))
    }
    /// Raise the flag: every later [`Cancel::cancelled`] returns true.
    pub fn raise(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl Cancel for Flag {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// The most threads [`watched`] starts.
pub const MAX_THREADS: usize = 1024;

/// Run `work` on a pool of `threads` threads (0: one per core, or `RAYON_NUM_THREADS`)
/// while the calling thread watches. Every 50 ms it asks `cancel` and `poll` (false:
/// stop); the [`Cancel`] handed to `work`, with the pool's thread count, then reports
/// cancelled. Why the caller watches: a cancel may only be answerable on its own thread
/// (Python's signal handlers run on the main thread), which must stay out of the pool.
pub fn watched<T: Send>(
    threads: usize,
    name: &str,
    cancel: &dyn Cancel,
    mut poll: impl FnMut() -> bool,
    work: impl FnOnce(&dyn Cancel, usize) -> T + Send,
) -> crate::Result<T> {
    use std::sync::mpsc;
    use std::time::Duration;
    if threads > MAX_THREADS {
        return Err(crate::Error::invalid(
            "threads",
            threads,
            format!("0 (all cores) to {MAX_THREADS}"),
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name({
            let name = name.to_owned();
            move |k| format!("prp3-{name}-{k}")
        })
        .build()
        .map_err(|e| crate::Error::Io(format!("cannot start the {name} threads: {e}")))?;
    let stop = Flag::new();
    // Workers see a stop through this: the caller's cancel, or our own flag.
    struct Either<'a>(&'a dyn Cancel, &'a Flag);
    impl Cancel for Either<'_> {
        fn cancelled(&self) -> bool {
            self.1.cancelled() || self.0.cancelled()
        }
    }
    let worker_cancel = Either(cancel, &stop);
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel::<()>();
        let (pool, worker_cancel) = (&pool, &worker_cancel);
        // Builder, not `s.spawn`: out of threads or memory is an error here, not a panic.
        let handle = std::thread::Builder::new()
            .name(format!("prp3-{name}-work"))
            .spawn_scoped(s, move || {
                let out = pool.install(|| work(worker_cancel, pool.current_num_threads()));
                let _ = tx.send(());
                out
            })
            .map_err(|e| crate::Error::Io(format!("cannot start the {name} threads: {e}")))?;
        loop {
            match rx.recv_timeout(Duration::from_millis(50)) {
                Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if cancel.cancelled() || !poll() {
                        stop.raise();
                    }
                }
            }
        }
        handle
            .join()
            .map_err(|_| crate::Error::Io(format!("internal error: a {name} thread panicked")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    #[test]
    fn watched_returns_the_work_and_stops_it_on_a_cancel_or_a_false_poll() {
        let v = watched(2, "test", &Never, || true, |_, n| n).unwrap();
        assert_eq!(v, 2);
        // A raised caller flag: the workers' Cancel reports it from the start.
        let flag = Flag::new();
        flag.raise();
        assert!(watched(2, "test", &flag, || true, |c, _| c.cancelled()).unwrap());
        // A poll that says stop: the work, spinning until told, ends.
        let polls = AtomicUsize::new(0);
        let stopped = watched(
            1,
            "test",
            &Never,
            || polls.fetch_add(1, Ordering::Relaxed) < 2,
            |c, _| {
                while !c.cancelled() {
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                true
            },
        )
        .unwrap();
        assert!(stopped && polls.load(Ordering::Relaxed) >= 3);
    }
}
