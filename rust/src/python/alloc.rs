//! Room for the work before it starts: Rust aborts the process when an allocation fails
//! (it cannot be caught on stable Rust), so a call that is about to allocate much first
//! asks for the room, and a refusal (an address-space limit, `ulimit -v`) is an error.

use crate::Error;

/// The working memory one sweep call needs besides its results: each thread's
/// simulations (recorded responses, the lookup surface's neighbourhood), bytes.
pub const SWEEP_WORKING_BYTES: usize = 32 << 20;

/// Reserve (without touching) and release `bytes`; `what` names the request.
pub fn headroom(what: &str, bytes: usize) -> crate::Result<()> {
    let mut probe: Vec<u8> = Vec::new();
    probe.try_reserve_exact(bytes).map_err(|_| {
        Error::Io(format!(
            "out of memory: {what} needs about {} MiB that cannot be had",
            bytes.div_ceil(1 << 20)
        ))
    })
}
