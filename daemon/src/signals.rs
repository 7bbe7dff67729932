//! SIGINT, SIGTERM and SIGHUP, through `signal-hook`'s iterator on its own thread,
//! forwarded to the daemon's channel (the handler itself only writes to a pipe, so
//! nothing unsafe runs in signal context).

use crate::error::Fatal;
use crate::Msg;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use std::sync::mpsc::Sender;

/// Starts forwarding the three signals to `tx`.
pub fn forward(tx: Sender<Msg>) -> Result<(), Fatal> {
    let mut signals = Signals::new([SIGINT, SIGTERM, SIGHUP])
        .map_err(|e| Fatal::Env(format!("cannot install signal handlers: {e}")))?;
    std::thread::Builder::new()
        .name("densifyd-signals".into())
        .spawn(move || {
            for s in signals.forever() {
                if tx.send(Msg::Signal(s)).is_err() {
                    return;
                }
            }
        })
        .map_err(|e| Fatal::Env(format!("cannot start the signal thread: {e}")))?;
    Ok(())
}
