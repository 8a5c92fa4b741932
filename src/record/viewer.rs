//! The sink for `--connect`: Rerun's gRPC sink behind a queue whose waits are bounded.
//!
//! Rerun's gRPC client blocks a log call once its queue is full, and keeps it blocked for as
//! long as the viewer does not read (a viewer suspended, a listener that is not a viewer):
//! the simulation would stop with it. Here a thread of our own feeds the gRPC sink; a message
//! that cannot be queued within [`STALL`] marks the viewer as stalled, and from then on
//! messages are dropped and counted instead of waited for. A viewer that only reads slowly
//! still slows the run down (backpressure) as before.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use rerun::log::{ChunkBatcherConfig, LogMsg};
use rerun::sink::{GrpcSink, LogSink, SinkFlushError};

/// How long a log call may wait for room in the queue before the viewer counts as stalled.
pub const STALL: Duration = Duration::from_secs(5);

/// The longest any flush waits.
pub const FLUSH_LIMIT: Duration = super::DELIVERY_TIMEOUT;

enum Cmd {
    Msg(Box<LogMsg>),
    Flush(mpsc::Sender<Result<(), SinkFlushError>>),
}

/// What the sink could not deliver.
#[derive(Debug, Default)]
pub struct Losses {
    stalled: AtomicBool,
    dropped: AtomicU64,
}

impl Losses {
    /// A warning when something was not delivered.
    pub fn warning(&self, url: &str) -> Option<String> {
        let dropped = self.dropped.load(Ordering::SeqCst);
        (dropped > 0).then(|| {
            format!(
                "the viewer at {url} stopped taking the recording (nothing taken for {} s); {dropped} messages were not delivered",
                STALL.as_secs()
            )
        })
    }
}

pub struct BoundedGrpcSink {
    tx: SyncSender<Cmd>,
    losses: Arc<Losses>,
}

impl BoundedGrpcSink {
    pub fn new(inner: GrpcSink) -> (Self, Arc<Losses>) {
        let (tx, rx) = mpsc::sync_channel(64);
        std::thread::Builder::new()
            .name("firetwin-viewer".into())
            .spawn(move || forward(&inner, &rx))
            .expect("the viewer thread starts");
        let losses = Arc::new(Losses::default());
        (
            Self {
                tx,
                losses: losses.clone(),
            },
            losses,
        )
    }

    /// Queues `cmd`, waiting at most [`STALL`]; `false` if it was not queued.
    fn queue(&self, mut cmd: Cmd) -> bool {
        if self.losses.stalled.load(Ordering::SeqCst) {
            return false;
        }
        let deadline = Instant::now() + STALL;
        loop {
            match self.tx.try_send(cmd) {
                Ok(()) => return true,
                Err(TrySendError::Disconnected(_)) => return false,
                Err(TrySendError::Full(back)) => {
                    if Instant::now() >= deadline {
                        self.losses.stalled.store(true, Ordering::SeqCst);
                        return false;
                    }
                    cmd = back;
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        }
    }
}

/// Runs on its own thread: hands the messages to the gRPC sink (which may block for good on a
/// stalled viewer; then this thread is simply left behind when the process ends).
fn forward(inner: &GrpcSink, rx: &Receiver<Cmd>) {
    while let Ok(cmd) = rx.recv() {
        match cmd {
            Cmd::Msg(msg) => inner.send(*msg),
            Cmd::Flush(done) => {
                let _ = done.send(inner.flush_blocking(FLUSH_LIMIT));
            }
        }
    }
}

impl LogSink for BoundedGrpcSink {
    fn send(&self, msg: LogMsg) {
        if !self.queue(Cmd::Msg(Box::new(msg))) {
            self.losses.dropped.fetch_add(1, Ordering::SeqCst);
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let (done_tx, done_rx) = mpsc::channel();
        if !self.queue(Cmd::Flush(done_tx)) {
            return Err(SinkFlushError::failed("the viewer stopped taking data"));
        }
        match done_rx.recv_timeout(timeout.min(FLUSH_LIMIT)) {
            Ok(result) => result,
            Err(_) => Err(SinkFlushError::Timeout),
        }
    }

    fn default_batcher_config(&self) -> ChunkBatcherConfig {
        // As Rerun's gRPC sink: a live stream.
        ChunkBatcherConfig::LOW_LATENCY
    }
}
