//! The worker threads that renders run on: one rayon pool per process and
//! thread count.
//!
//! Design rule: no per-call thread spawning, and safe after `fork`. Rayon's
//! global pool is not fork-safe: a child process inherits the pool's
//! bookkeeping but not its threads, so the first parallel call in the child
//! would wait forever. The binding therefore keeps its own pools and records
//! the process id each was built in; a render in a forked child (a different
//! process id) builds a fresh pool for that process, once. The parent's pools
//! are left alone in the child (their threads do not exist there, and their
//! memory belongs to the copy of the parent's address space).
//!
//! A render runs on the pool of the thread count it asks for (`threads=`),
//! else of the default count: `glint.set_threads(n)`, else
//! `RAYON_NUM_THREADS`, else one per core. Each count's pool is built on
//! first use and kept (at most one pool per count, no locks: a slot per
//! count).

use std::ptr;
use std::sync::atomic::{AtomicPtr, AtomicUsize, Ordering};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// The most worker threads a render may ask for (the core's limit, as
/// `glint --threads`).
pub const MAX_THREADS: usize = glint::MAX_THREADS;

struct ProcessPool {
    pid: u32,
    pool: rayon::ThreadPool,
}

/// Slot `n`: the current process's pool of `n` threads, or null; slot 0: the
/// pool of rayon's default count. Entries are leaked on purpose: a pool lives
/// as long as its process.
static POOLS: [AtomicPtr<ProcessPool>; MAX_THREADS + 1] = [const { AtomicPtr::new(ptr::null_mut()) }; MAX_THREADS + 1];

/// The count `glint.set_threads` chose; 0 for rayon's default.
static DEFAULT_THREADS: AtomicUsize = AtomicUsize::new(0);

/// Check a `threads` argument: `None` or 0 mean the default count.
pub fn thread_argument(threads: Option<i64>, name: &str) -> PyResult<usize> {
    match threads {
        None => Ok(0),
        Some(n) if (0..=MAX_THREADS as i64).contains(&n) => Ok(n as usize),
        Some(n) => Err(PyValueError::new_err(format!(
            "{name}: must be from 1 to {MAX_THREADS} (or 0 or None: the default), got {n}"
        ))),
    }
}

/// Make `threads` (0: rayon's default) the count of renders that ask for none.
pub fn set_default(threads: usize) {
    DEFAULT_THREADS.store(threads, Ordering::Relaxed);
}

/// The pool of `threads` workers (0: the default count).
fn pool(threads: usize) -> PyResult<&'static rayon::ThreadPool> {
    let threads = if threads == 0 { DEFAULT_THREADS.load(Ordering::Relaxed) } else { threads };
    let slot = &POOLS[threads.min(MAX_THREADS)];
    let pid = std::process::id();
    loop {
        let current = slot.load(Ordering::Acquire);
        // SAFETY: non-null entries are leaked boxes, never freed.
        if let Some(entry) = unsafe { current.as_ref() } {
            if entry.pid == pid {
                return Ok(&entry.pool);
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("glint-{i}"))
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start glint's worker threads: {e}")))?;
        let fresh = Box::into_raw(Box::new(ProcessPool { pid, pool }));
        match slot.compare_exchange(current, fresh, Ordering::AcqRel, Ordering::Acquire) {
            // SAFETY: `fresh` is now the leaked entry of this process.
            Ok(_) => return Ok(unsafe { &(*fresh).pool }),
            Err(_) => {
                // Another thread of this process installed one first; drop
                // ours (its threads are alive, so this is an ordinary drop)
                // and use theirs.
                // SAFETY: `fresh` was never shared.
                drop(unsafe { Box::from_raw(fresh) });
            }
        }
    }
}

/// Run `f` on the pool of `threads` workers (0: the default count) with the
/// GIL released.
pub fn run<T: Send, F: FnOnce() -> T + Send>(py: Python<'_>, threads: usize, f: F) -> PyResult<T> {
    let pool = pool(threads)?;
    Ok(py.detach(|| pool.install(f)))
}

/// The number of worker threads renders that ask for no count use.
pub fn threads() -> PyResult<usize> {
    Ok(pool(0)?.current_num_threads())
}
