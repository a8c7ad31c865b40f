//! SIGINT (Ctrl-C) and SIGTERM (a scheduler's stop): the first asks the running command to
//! stop at the next block of steps, so finished runs stay complete, unfinished ones leave
//! nothing, and the command prints what finished and exits 130 (SIGINT) or 143 (SIGTERM).
//! A second signal ends the process at once, with the same status; the next writer of the
//! folder cleans what it left.

use crate::ExitCode;
use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

struct Flags {
    stop: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

static FLAGS: OnceLock<Flags> = OnceLock::new();

/// Installs the handlers (once; later calls do nothing). Without them (an error here) the
/// signals keep their default action, which kills the process.
pub(crate) fn install() -> std::io::Result<()> {
    if FLAGS.get().is_some() {
        return Ok(());
    }
    let flags = Flags {
        stop: Arc::new(AtomicBool::new(false)),
        signal: Arc::new(AtomicUsize::new(0)),
    };
    for sig in [SIGINT, SIGTERM] {
        // Registered first, so it sees the flag as it was before this signal.
        signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&flags.stop))?;
        signal_hook::flag::register_usize(sig, Arc::clone(&flags.signal), sig as usize)?;
        signal_hook::flag::register(sig, Arc::clone(&flags.stop))?;
    }
    let _ = FLAGS.set(flags);
    Ok(())
}

/// Whether a stop was asked for.
pub(crate) fn requested() -> bool {
    FLAGS.get().is_some_and(|f| f.stop.load(Ordering::Relaxed))
}

/// The signal received, by name.
pub(crate) fn name() -> &'static str {
    match FLAGS.get().map(|f| f.signal.load(Ordering::Relaxed) as i32) {
        Some(SIGTERM) => "SIGTERM",
        _ => "SIGINT",
    }
}

/// The exit status of a command stopped by the signal: 128 + its number (130, 143).
pub(crate) fn exit_code() -> ExitCode {
    let sig = match FLAGS.get().map(|f| f.signal.load(Ordering::Relaxed) as i32) {
        Some(SIGTERM) => SIGTERM,
        _ => SIGINT,
    };
    ExitCode::from((128 + sig) as u8)
}
