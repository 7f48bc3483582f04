//! Flushing a sweep's file to disk in the background while the sweep goes on.

/// Flushes the file to disk on a thread of its own while the sweep goes on, so the final
/// `sync_all` before the rename has little left to do (it was 0.3 s of a 3 s sweep).
pub(crate) struct Syncer {
    tx: Option<std::sync::mpsc::SyncSender<()>>,
    thread: Option<std::thread::JoinHandle<std::io::Result<()>>>,
    synced_at: u64,
}

impl Syncer {
    /// Bytes written between two background flushes.
    const EVERY: u64 = 64 << 20;

    pub(crate) fn new(file: &std::fs::File) -> std::io::Result<Self> {
        let f = file.try_clone()?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<()>(1);
        let thread = std::thread::Builder::new()
            .name("trim-mcap-sync".into())
            .spawn(move || {
                while rx.recv().is_ok() {
                    f.sync_data()?;
                }
                Ok(())
            })?;
        Ok(Self {
            tx: Some(tx),
            thread: Some(thread),
            synced_at: 0,
        })
    }

    /// `pos` bytes have been handed to the file; ask for a flush every [`Self::EVERY`].
    pub(crate) fn written(&mut self, pos: u64) {
        if pos >= self.synced_at + Self::EVERY {
            if let Some(tx) = &self.tx {
                // A flush still running covers this one too: never wait for it.
                if tx.try_send(()).is_ok() {
                    self.synced_at = pos;
                }
            }
        }
    }

    /// Waits for the background flushes; returns the first error.
    pub(crate) fn finish(mut self) -> std::io::Result<()> {
        self.tx = None;
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(std::io::Error::other("the file-sync thread panicked")),
            None => Ok(()),
        }
    }
}
