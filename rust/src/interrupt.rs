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
