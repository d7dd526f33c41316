//! A request to stop long work: one process-wide flag (Ctrl-C in the REPL) and a token of
//! the current thread's own (a language server's background run, stopped by the next
//! edit), which the integrators and the engine's loops read, so abandoned work returns
//! [`super::AstroError::Interrupted`] instead of running on.

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

thread_local! {
    static TOKEN: RefCell<Option<Arc<AtomicBool>>> = const { RefCell::new(None) };
}

/// Asks all work under way to stop (safe to call from a signal handler: one atomic store).
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Withdraws the request, before new work starts.
pub fn clear() {
    REQUESTED.store(false, Ordering::Relaxed);
}

/// Runs `f` on this thread with `token` as its own stop request: setting the token stops
/// the work `f` does on this thread (work it hands to a pool stops at its next check on
/// this thread).
pub fn with_token<T>(token: Arc<AtomicBool>, f: impl FnOnce() -> T) -> T {
    TOKEN.with(|t| *t.borrow_mut() = Some(token));
    let out = f();
    TOKEN.with(|t| *t.borrow_mut() = None);
    out
}

/// Whether work should stop.
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
        || TOKEN.with(|t| {
            t.borrow()
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_stops_its_own_thread_only() {
        let token = Arc::new(AtomicBool::new(false));
        let seen = with_token(token.clone(), || {
            let before = requested();
            token.store(true, Ordering::Relaxed);
            let other = std::thread::spawn(requested).join().unwrap();
            (before, requested(), other)
        });
        assert_eq!(seen, (false, true, false));
        assert!(!requested());
    }
}
