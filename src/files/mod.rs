//! File utilities under every command's inputs and outputs: input files read with a size cap,
//! files written whole or not at all, the lock on an output folder, and the temp files a signal
//! handler removes. They know nothing of what the files hold.

pub mod atomic;
pub mod lock;
pub mod pending;
pub mod read;
