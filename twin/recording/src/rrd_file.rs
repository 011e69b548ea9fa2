//! A recording written as it is logged: the `.rrd` encoder on this process's temporary file
//! (`writer::partial_path`), optionally beside a live viewer (gRPC), with the file system's errors
//! kept so that a full disk reads "no space left on device writing PATH".
//!
//! Rerun's own `FileSink` writes on a thread and reports a failed write only as "File-writer
//! thread shut down prematurely"; this sink encodes on the logging thread with the same encoder
//! (`re_log_encoding`, the viewer's own format) and keeps the first I/O error.

use crate::writer::{partial_path, PendingFile, RecordingError, WriteError, APP_ID};
use re_log_encoding::{Encoder, EncodingOptions};
use rerun::blueprint::Blueprint;
use rerun::log::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};
use rerun::RecordingStream;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

/// The longest a flush of the live viewer's connection may wait.
const LIVE_FLUSH_TIMEOUT: Duration = Duration::from_secs(5);

/// The messages (chunks) a live viewer may lag behind before it is let go: about ten chunks of a
/// run, a few megabytes at most.
const LIVE_QUEUE_MESSAGES: usize = 256;

/// A recording's identity: its name in the viewer and, when given, a stable recording id (the
/// same scenario gives the same id, so a viewer replaces the old recording with the new).
pub(crate) struct RecordingName {
    pub name: String,
    pub id: Option<String>,
}

impl RecordingName {
    /// A name with a fresh recording id.
    pub fn unnamed(name: String) -> Self {
        Self { name, id: None }
    }
}

/// Where a recording goes besides its file.
#[derive(Clone, Debug, Default)]
pub enum Live {
    /// The file only.
    #[default]
    None,
    /// Also a running Rerun viewer, at its gRPC proxy address
    /// (`rerun+http://127.0.0.1:9876/proxy`).
    Connect(String),
}

/// Whether the file ends with Rerun's footer, the index of its chunks for random access.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Footer {
    /// Written: its index is kept in memory until the end, about 1 kB per chunk.
    Write,
    /// Not written, for a recording of unbounded length (a run streamed as it goes): the viewer
    /// reads the file from its start all the same, and memory stays bounded.
    Omit,
}

/// The encoder and the first I/O error, shared by the sink and its stream's owner.
struct FileState {
    encoder: Option<Encoder<TrackedFile>>,
    error: Option<std::io::Error>,
}

/// A buffered file that keeps (a copy of the kind of) the first write error.
struct TrackedFile {
    file: std::io::BufWriter<std::fs::File>,
    error: Arc<Mutex<Option<std::io::ErrorKind>>>,
    raw_error: Arc<Mutex<Option<std::io::Error>>>,
}

impl TrackedFile {
    fn keep(&self, e: std::io::Error) -> std::io::Error {
        let kind = e.kind();
        let mut raw = self
            .raw_error
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        let copy = std::io::Error::new(kind, e.to_string());
        if raw.is_none() {
            *raw = Some(e);
        }
        *self.error.lock().unwrap_or_else(PoisonError::into_inner) = Some(kind);
        copy
    }
}

impl Write for TrackedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.write(buf).map_err(|e| self.keep(e))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush().map_err(|e| self.keep(e))
    }
}

/// The sink on the file.
struct RrdFileSink {
    state: Arc<Mutex<FileState>>,
}

impl RrdFileSink {
    fn with_state<T>(&self, f: impl FnOnce(&mut FileState) -> T) -> T {
        f(&mut self.state.lock().unwrap_or_else(PoisonError::into_inner))
    }
}

impl LogSink for RrdFileSink {
    fn send(&self, msg: LogMsg) {
        self.with_state(|s| {
            if s.error.is_some() {
                return;
            }
            if let Some(encoder) = s.encoder.as_mut() {
                if let Err(e) = encoder.append(&msg) {
                    s.error = Some(std::io::Error::other(e.to_string()));
                }
            }
        });
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        self.with_state(|s| {
            if let Some(encoder) = s.encoder.as_mut() {
                if let Err(e) = encoder.flush_blocking() {
                    s.error.get_or_insert(std::io::Error::other(e.to_string()));
                }
            }
            match &s.error {
                Some(e) => Err(SinkFlushError::failed(e.to_string())),
                None => Ok(()),
            }
        })
    }
}

/// What the live viewer's thread is asked to do.
enum LiveCmd {
    Send(LogMsg),
    Flush(SyncSender<bool>, Duration),
}

/// A live viewer behind a queue and a thread of its own, so that a viewer that is slow, gone or
/// never there holds up neither the file nor the run: Rerun's gRPC sink blocks its caller once
/// its own queue is full, which beside a file sink would stop the file too. A viewer that has not
/// taken what was sent within a flush's timeout (`LIVE_FLUSH_TIMEOUT` for a run's chunks), or
/// lags more than `LIVE_QUEUE_MESSAGES` behind, is let go (`RrdStream::live_dropped`); the file
/// goes on.
struct LiveSink {
    tx: SyncSender<LiveCmd>,
    dropped: Arc<AtomicBool>,
}

impl LiveSink {
    fn new(
        uri: rerun::external::re_uri::ProxyUri,
        dropped: Arc<AtomicBool>,
    ) -> std::io::Result<Self> {
        let (tx, rx) = sync_channel::<LiveCmd>(LIVE_QUEUE_MESSAGES);
        std::thread::Builder::new()
            .name("live viewer".into())
            .spawn(move || {
                let grpc = rerun::sink::GrpcSink::new(uri);
                for cmd in rx {
                    match cmd {
                        LiveCmd::Send(msg) => grpc.send(msg),
                        LiveCmd::Flush(done, timeout) => {
                            let _ = done.send(grpc.flush_blocking(timeout).is_ok());
                        }
                    }
                }
                // The gRPC sink's drop waits for its queue without a limit: the thread is left to
                // it, and the process does not wait for the thread.
                std::mem::forget(grpc);
            })?;
        Ok(Self { tx, dropped })
    }

    fn let_go(&self) {
        self.dropped.store(true, Ordering::Relaxed);
    }
}

impl LogSink for LiveSink {
    fn send(&self, msg: LogMsg) {
        if self.dropped.load(Ordering::Relaxed) {
            return;
        }
        match self.tx.try_send(LiveCmd::Send(msg)) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => self.let_go(),
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        if self.dropped.load(Ordering::Relaxed) {
            return Ok(());
        }
        // A flush without a limit (the stream's own, of `flush_async`) waits no longer than a
        // run's chunk does: beside the file, a viewer may not hold it up without end.
        let timeout = timeout.min(LIVE_FLUSH_TIMEOUT);
        let (done_tx, done_rx) = sync_channel(1);
        let answered = self.tx.try_send(LiveCmd::Flush(done_tx, timeout)).is_ok()
            && matches!(
                done_rx.recv_timeout(timeout.saturating_add(Duration::from_millis(500))),
                Ok(true)
            );
        if answered {
            Ok(())
        } else {
            // Not connected within the gRPC client's connection timeout, cut off, or more than
            // `timeout` behind: the viewer is let go, and the file is not held up again.
            self.let_go();
            Err(SinkFlushError::failed("the live viewer does not answer"))
        }
    }
}

/// A recording being written: its stream, the file's state, the temporary and the target.
pub struct RrdStream {
    rec: RecordingStream,
    state: Arc<Mutex<FileState>>,
    raw_error: Arc<Mutex<Option<std::io::Error>>>,
    live: Option<String>,
    live_dropped: Arc<AtomicBool>,
    pending: Option<PendingFile>,
}

impl RrdStream {
    /// Opens this process's temporary for `path` and a stream on it (and on a live viewer), and
    /// sends the layout first: a viewer that sees data before a layout may build its own.
    pub(crate) fn create(
        path: &Path,
        name: RecordingName,
        blueprint: Blueprint,
        live: &Live,
        footer: Footer,
    ) -> Result<Self, RecordingError> {
        let pending = PendingFile::new(path);
        let partial = partial_path(path);
        let write_error = |source: WriteError| RecordingError::from_write(path, source);
        let file = std::fs::File::create(&partial).map_err(|e| write_error(e.into()))?;
        let kind = Arc::new(Mutex::new(None));
        let raw_error = Arc::new(Mutex::new(None));
        let tracked = TrackedFile {
            file: std::io::BufWriter::with_capacity(1 << 20, file),
            error: kind,
            raw_error: raw_error.clone(),
        };
        let mut encoder = Encoder::new_eager(
            re_build_info::CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            tracked,
        )
        .map_err(|e| write_error(WriteError::Other(e.to_string())))?;
        if footer == Footer::Omit {
            encoder.do_not_emit_footer();
        }
        let state = Arc::new(Mutex::new(FileState {
            encoder: Some(encoder),
            error: None,
        }));
        let builder = rerun::RecordingStreamBuilder::new(APP_ID).recording_name(name.name);
        // A file opens in its layout unless the viewer holds one the user made for the twin (the
        // layout is the application's default). A running viewer has already made a layout of
        // its own for the recording by the time the layout arrives (it draws between messages):
        // streamed live, the layout is made the active one.
        let mut builder = match live {
            Live::None => builder.with_default_blueprint(blueprint),
            Live::Connect(_) => builder.with_blueprint(blueprint),
        };
        if let Some(id) = name.id {
            // A recording id of one's own turns the recording's properties (its name) off.
            builder = builder.recording_id(id).send_properties(true);
        }
        let file_sink: Box<dyn LogSink> = Box::new(RrdFileSink {
            state: state.clone(),
        });
        let live_dropped = Arc::new(AtomicBool::new(false));
        let mut sinks = vec![file_sink];
        let live_url = match live {
            Live::None => None,
            Live::Connect(url) => {
                let uri: rerun::external::re_uri::ProxyUri =
                    url.parse().map_err(|e: rerun::external::re_uri::Error| {
                        write_error(WriteError::Other(format!("the viewer address {url}: {e}")))
                    })?;
                let viewer = LiveSink::new(uri, live_dropped.clone()).map_err(|e| {
                    write_error(WriteError::Other(format!("the viewer thread: {e}")))
                })?;
                sinks.push(Box::new(viewer));
                Some(url.clone())
            }
        };
        // The stream is made with its sinks, so that the layout, sent as it is made, reaches
        // them first (a stream made buffered and given its sinks later loses the viewer's
        // default layout).
        let rec = builder
            .set_sinks(sinks)
            .map_err(|e| write_error(WriteError::Stream(e)))?;
        // The layout goes to the sinks on the stream's message channel and the data on its
        // batcher's: flushed here, the layout is whole in the file (and the viewer) before the
        // first data, and the viewer never builds a layout of its own.
        let _ = rec.flush_with_timeout(LIVE_FLUSH_TIMEOUT);
        let stream = RrdStream {
            rec,
            state,
            raw_error,
            live: live_url,
            live_dropped,
            pending: Some(pending),
        };
        Ok(stream)
    }

    /// The stream to log to.
    pub fn rec(&self) -> &RecordingStream {
        &self.rec
    }

    /// The error of the file so far, as the caller sees it.
    pub fn check(&self) -> Result<(), RecordingError> {
        let failed = self
            .state
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .error
            .is_some();
        if failed {
            return Err(self.error());
        }
        Ok(())
    }

    /// The file this stream becomes.
    pub fn target_path(&self) -> &Path {
        self.pending
            .as_ref()
            .map_or(Path::new(""), PendingFile::path)
    }

    /// The recording error for the file's first failure.
    fn error(&self) -> RecordingError {
        let path = self.target_path().to_owned();
        let raw = self
            .raw_error
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        let state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        let io = raw.unwrap_or_else(|| match &state.error {
            Some(e) => std::io::Error::new(e.kind(), e.to_string()),
            None => std::io::Error::other("the recording stream failed"),
        });
        RecordingError::from_write(&path, io.into())
    }

    /// Flushes what was logged to the file (and to the live viewer, which may lag).
    pub fn flush(&self) -> Result<(), RecordingError> {
        // The file sink's flush cannot time out; a live viewer that is gone or slow is not an
        // error of the recording.
        let _ = self.rec.flush_with_timeout(LIVE_FLUSH_TIMEOUT);
        {
            let mut s = self.state.lock().unwrap_or_else(PoisonError::into_inner);
            if let Some(encoder) = s.encoder.as_mut() {
                if let Err(e) = encoder.flush_blocking() {
                    s.error.get_or_insert(std::io::Error::other(e.to_string()));
                }
            }
        }
        self.check()
    }

    /// Hands what was logged on to the file (and the live viewer) without waiting for it, and
    /// reports a write that already failed.
    pub fn flush_async(&self) -> Result<(), RecordingError> {
        let _ = self.rec.flush_async();
        self.check()
    }

    /// Waits until what was logged before is written (to the file; to a live viewer for at most
    /// `LIVE_FLUSH_TIMEOUT`), and reports a write that failed: the back-pressure that keeps at
    /// most one chunk in flight, so that a writer slower than the run (a busy machine, a slow
    /// viewer) slows the run instead of piling the chunks up in memory.
    pub fn wait_written(&self) -> Result<(), RecordingError> {
        let timeout = if self.live.is_some() {
            LIVE_FLUSH_TIMEOUT
        } else {
            Duration::MAX
        };
        let _ = self.rec.flush_with_timeout(timeout);
        self.check()
    }

    /// The live viewer's address, when streaming to one.
    pub fn live(&self) -> Option<&str> {
        self.live.as_deref()
    }

    /// Whether the live viewer was let go (it did not answer, or lagged too far behind); the
    /// file is written all the same.
    pub fn live_dropped(&self) -> bool {
        self.live_dropped.load(Ordering::Relaxed)
    }

    /// Flushes, ends the file (the footer) and returns it, complete, to be renamed into place
    /// (`PendingFile::commit`, or with others by `writer::commit_together`).
    pub fn finish(mut self) -> Result<PendingFile, RecordingError> {
        self.flush()?;
        {
            let mut s = self.state.lock().unwrap_or_else(PoisonError::into_inner);
            if let Some(mut encoder) = s.encoder.take() {
                let end = encoder.finish().and_then(|()| encoder.into_inner());
                match end {
                    Ok(mut file) => {
                        let synced = file.flush().and_then(|()| file.file.get_ref().sync_all());
                        if let Err(e) = synced {
                            s.error.get_or_insert(e);
                        }
                    }
                    Err(e) => {
                        s.error.get_or_insert(std::io::Error::other(e.to_string()));
                    }
                }
            }
        }
        self.check()?;
        self.pending.take().ok_or_else(|| {
            RecordingError::from_write(Path::new(""), WriteError::Other("finished twice".into()))
        })
    }
}

/// Writes a recording with the layout `blueprint` to `path` atomically (and to a live viewer
/// when `live` names one): the layout first (a viewer that sees data before a layout may build
/// its own), then what `log` logs, flushed.
pub(crate) fn write_rrd_atomically(
    path: &Path,
    name: RecordingName,
    blueprint: Blueprint,
    live: &Live,
    log: impl FnOnce(&RecordingStream) -> Result<(), WriteError>,
) -> Result<(), RecordingError> {
    let stream = RrdStream::create(path, name, blueprint, live, Footer::Write)?;
    log(stream.rec()).map_err(|source| RecordingError::from_write(path, source))?;
    stream.finish()?.commit()
}

/// Whether a viewer listens at `url` (`rerun+http://HOST:PORT/proxy`): a TCP connection to its
/// port within `within` (tried every 100 ms, for a viewer that is still starting). The error says
/// why not, for a message that names the address.
pub fn viewer_listening(url: &str, within: Duration) -> Result<(), String> {
    use std::net::ToSocketAddrs;
    let uri: rerun::external::re_uri::ProxyUri = url
        .parse()
        .map_err(|e: rerun::external::re_uri::Error| format!("not a viewer address ({e})"))?;
    let host = uri.origin.format_host();
    let host = host.trim_start_matches('[').trim_end_matches(']');
    let start = std::time::Instant::now();
    loop {
        let addrs: Vec<_> = (host, uri.origin.port)
            .to_socket_addrs()
            .map_err(|e| format!("cannot resolve {host}: {e}"))?
            .collect();
        let reached = addrs
            .iter()
            .any(|a| std::net::TcpStream::connect_timeout(a, Duration::from_millis(500)).is_ok());
        if reached {
            return Ok(());
        }
        if start.elapsed() >= within {
            return Err(format!(
                "no viewer listens at {host}:{} (start one with `rerun`, or use --spawn)",
                uri.origin.port
            ));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}
