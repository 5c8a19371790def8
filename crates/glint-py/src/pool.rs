//! The worker threads that renders run on: one rayon pool per process.
//!
//! Design rule: no per-call thread spawning, and safe after `fork`. Rayon's
//! global pool is not fork-safe: a child process inherits the pool's
//! bookkeeping but not its threads, so the first parallel call in the child
//! would wait forever. The binding therefore keeps its own pool and records
//! the process id it was built in; a render in a forked child (a different
//! process id) builds a fresh pool for that process, once. The parent's pool
//! is left alone in the child (its threads do not exist there, and its memory
//! belongs to the copy of the parent's address space). The number of threads
//! follows `RAYON_NUM_THREADS`, else one per core.

use std::ptr;
use std::sync::atomic::{AtomicPtr, Ordering};

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

struct ProcessPool {
    pid: u32,
    pool: rayon::ThreadPool,
}

/// The current process's pool, or null. Entries are leaked on purpose: a
/// pool lives as long as its process.
static POOL: AtomicPtr<ProcessPool> = AtomicPtr::new(ptr::null_mut());

fn pool() -> PyResult<&'static rayon::ThreadPool> {
    let pid = std::process::id();
    loop {
        let current = POOL.load(Ordering::Acquire);
        // SAFETY: non-null entries are leaked boxes, never freed.
        if let Some(entry) = unsafe { current.as_ref() } {
            if entry.pid == pid {
                return Ok(&entry.pool);
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .thread_name(|i| format!("glint-{i}"))
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start glint's worker threads: {e}")))?;
        let fresh = Box::into_raw(Box::new(ProcessPool { pid, pool }));
        match POOL.compare_exchange(current, fresh, Ordering::AcqRel, Ordering::Acquire) {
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

/// Run `f` on the process's pool with the GIL released.
pub fn run<T: Send, F: FnOnce() -> T + Send>(py: Python<'_>, f: F) -> PyResult<T> {
    let pool = pool()?;
    Ok(py.detach(|| pool.install(f)))
}

/// The number of worker threads renders use.
pub fn threads() -> PyResult<usize> {
    Ok(pool()?.current_num_threads())
}
