//! SIGINT and SIGTERM: how each subcommand ends when interrupted, told apart so the exit code
//! says which (130 = 128 + SIGINT, 143 = 128 + SIGTERM, the shell convention).
//!
//! [`exit_on_signal`] (simulate): the temp files still being written are removed
//! ([`remove_pending`]) and the process exits at once; nothing half-written remains.
//! [`stop_on_signal`] (tune, compare): the first signal sets a flag the work polls, so it ends
//! early and writes what it finished; a second signal exits at once as above.
//! A SIGKILL cannot be caught: its temp files are removed by the next run into that folder
//! (`crate::files::atomic::remove_stale_temp_files`).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

use super::output::note_line as note;
use crate::files::atomic::remove_pending;

/// The last signal received (0: none).
static RECEIVED: AtomicI32 = AtomicI32::new(0);

/// The exit code for an interrupted run: 130 after SIGINT (the default), 143 after SIGTERM.
pub fn interrupted_exit_code() -> u8 {
    match RECEIVED.load(Ordering::SeqCst) {
        SIGTERM => 143,
        _ => 130,
    }
}

fn name(signal: i32) -> &'static str {
    if signal == SIGTERM {
        "SIGTERM"
    } else {
        "SIGINT"
    }
}

/// Removes the pending temp files and exits with 128 + `signal`.
fn exit_now(signal: i32) -> ! {
    let removed = remove_pending();
    note(format!(
        "susp: {}; stopped, {removed} unfinished file{} removed",
        name(signal),
        if removed == 1 { "" } else { "s" }
    ));
    std::process::exit(128 + signal)
}

/// Runs `on_signal` on a background thread for every SIGINT/SIGTERM. Returns false if the
/// handlers could not be installed (the run then simply has the default behaviour).
fn listen(mut on_signal: impl FnMut(i32) + Send + 'static) -> bool {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM]) else {
        return false;
    };
    std::thread::spawn(move || {
        for signal in signals.forever() {
            RECEIVED.store(signal, Ordering::SeqCst);
            on_signal(signal);
        }
    });
    true
}

/// SIGINT/SIGTERM remove the temp files being written and exit with 130/143.
pub fn exit_on_signal() {
    listen(|signal| exit_now(signal));
}

/// The first SIGINT/SIGTERM sets the returned flag (the work stops early, keeping what it
/// finished); a second one exits at once as [`exit_on_signal`].
pub fn stop_on_signal() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    listen(move |signal| {
        if flag.swap(true, Ordering::SeqCst) {
            exit_now(signal);
        }
        note(format!(
            "susp: {}; finishing the current step and writing what is done (again to stop now)",
            name(signal)
        ));
    });
    stop
}
