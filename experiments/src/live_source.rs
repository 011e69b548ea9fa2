//! Where `rig live` reads its samples: a TCP connection (made or accepted), UDP datagrams, standard
//! input or a file still being written, each through [`Patient`], which waits through the
//! source's pauses and ends the stream at its end, after an idle time or at an interrupt.

use crate::run_cmd::Interrupts;
use anyhow::{Context, Result};
use std::io::{BufRead, BufReader, Read};
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Where the samples come from.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceSpec {
    /// `tcp://HOST:PORT`: connect to it, or with `--listen` accept one client on it.
    Tcp(String),
    /// `udp://HOST:PORT`: receive datagrams on it (one or more lines each).
    Udp(String),
    /// `-`: standard input.
    Stdin,
    /// A file, followed as it grows.
    File(PathBuf),
}

/// Parses `tcp://HOST:PORT`, `udp://HOST:PORT`, `-` or a path.
pub fn parse_source(text: &str) -> Result<SourceSpec> {
    if text == "-" {
        return Ok(SourceSpec::Stdin);
    }
    if let Some((scheme, rest)) = text.split_once("://") {
        let addr = rest.trim_end_matches('/').to_owned();
        if addr
            .rsplit_once(':')
            .is_none_or(|(_, p)| p.parse::<u16>().is_err())
        {
            anyhow::bail!("SOURCE {text}: `{rest}` is not HOST:PORT (allowed: tcp://HOST:PORT, udp://HOST:PORT, - or a file)");
        }
        return match scheme {
            "tcp" => Ok(SourceSpec::Tcp(addr)),
            "udp" => Ok(SourceSpec::Udp(addr)),
            other => anyhow::bail!(
                "SOURCE {text}: unknown scheme `{other}` (allowed: tcp://HOST:PORT, udp://HOST:PORT, - or a file)"
            ),
        };
    }
    Ok(SourceSpec::File(PathBuf::from(text)))
}

/// A source read by a thread as fast as it comes into a bounded queue of lines (a UDP socket: a
/// datagram each, with a line end when it has none; with `--drop-when-late`, any stream: a line
/// each), so that a pause of the twin neither overflows a socket's buffer nor holds the sender
/// back; a line that finds the queue full is dropped and counted. An empty queue for a moment is
/// `WouldBlock`, for [`Patient`].
struct Queued {
    rx: std::sync::mpsc::Receiver<Vec<u8>>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    pending: Vec<u8>,
    at: usize,
}

/// Lines the queue of [`Queued`] holds (about 6 MB of probe lines; 6.5 s at 10 kHz).
const QUEUE_LINES: usize = 1 << 16;

/// What the thread of [`Queued`] reads from.
enum QueueFrom {
    /// Datagrams.
    Udp(UdpSocket),
    /// Lines of a byte stream (it ends the queue at its end or at an error).
    Lines(Box<dyn Read + Send>),
}

impl Queued {
    fn new(from: QueueFrom, dropped: std::sync::Arc<std::sync::atomic::AtomicU64>) -> Self {
        use std::sync::atomic::Ordering;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<u8>>(QUEUE_LINES);
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let halt = stop.clone();
        // `false` once the receiver is gone.
        let send = move |line: Vec<u8>| match tx.try_send(line) {
            Ok(()) => true,
            Err(std::sync::mpsc::TrySendError::Full(_)) => {
                dropped.fetch_add(1, Ordering::Relaxed);
                true
            }
            Err(std::sync::mpsc::TrySendError::Disconnected(_)) => false,
        };
        std::thread::spawn(move || match from {
            QueueFrom::Udp(socket) => {
                let mut buf = vec![0u8; 65_536];
                while !halt.load(Ordering::Relaxed) {
                    let Ok(n) = socket.recv(&mut buf) else {
                        continue; // the read timeout: look at the stop flag again
                    };
                    let mut line = buf[..n].to_vec();
                    if line.last() != Some(&b'\n') {
                        line.push(b'\n');
                    }
                    if !send(line) {
                        return;
                    }
                }
            }
            QueueFrom::Lines(inner) => {
                let mut lines = BufReader::with_capacity(1 << 16, inner);
                loop {
                    // One whole line (or the stream's last, unterminated), through the pauses.
                    let mut line = Vec::with_capacity(128);
                    loop {
                        if halt.load(Ordering::Relaxed) {
                            return;
                        }
                        match lines.read_until(b'\n', &mut line) {
                            Ok(0) if line.is_empty() => return,
                            Ok(0) => break,
                            Ok(_) if line.last() == Some(&b'\n') => break,
                            Ok(_) => {}
                            Err(e)
                                if matches!(
                                    e.kind(),
                                    std::io::ErrorKind::WouldBlock
                                        | std::io::ErrorKind::TimedOut
                                        | std::io::ErrorKind::Interrupted
                                ) => {}
                            Err(_) => return,
                        }
                    }
                    if line.last() != Some(&b'\n') {
                        line.push(b'\n');
                    }
                    if !send(line) {
                        return;
                    }
                }
            }
        });
        Self {
            rx,
            stop,
            pending: Vec::new(),
            at: 0,
        }
    }
}

impl Drop for Queued {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

impl Read for Queued {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        if self.at >= self.pending.len() {
            match self.rx.recv_timeout(Duration::from_millis(100)) {
                Ok(line) => {
                    self.pending = line;
                    self.at = 0;
                }
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    return Err(std::io::ErrorKind::WouldBlock.into())
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return Ok(0),
            }
        }
        let n = out.len().min(self.pending.len() - self.at);
        out[..n].copy_from_slice(&self.pending[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

/// A file read as it grows: at its end, `WouldBlock` after a short wait (for [`Patient`]).
struct FollowFile {
    file: std::fs::File,
}

impl Read for FollowFile {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = self.file.read(out)?;
        if n == 0 {
            std::thread::sleep(Duration::from_millis(20));
            return Err(std::io::ErrorKind::WouldBlock.into());
        }
        Ok(n)
    }
}

/// Waits through a source's pauses (`WouldBlock`, a timed-out read): the stream ends at a real
/// end of file, after `idle` without data (UDP, a followed file), or at an interrupt.
pub struct Patient {
    inner: Box<dyn Read + Send>,
    interrupts: Interrupts,
    idle: Option<Duration>,
    last_data: Instant,
}

impl Read for Patient {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        loop {
            if self.interrupts.requested() {
                return Ok(0);
            }
            match self.inner.read(out) {
                Ok(n) => {
                    self.last_data = Instant::now();
                    return Ok(n);
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    if self
                        .idle
                        .is_some_and(|idle| self.last_data.elapsed() >= idle)
                    {
                        return Ok(0);
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }
}

/// How [`open`] reads its source.
pub struct OpenOptions {
    /// Accept one TCP client instead of connecting.
    pub listen: bool,
    /// End a UDP or file stream after this long without data \[s\].
    pub idle_s: f64,
    /// Read any stream through the queue of [`Queued`], dropping what finds it full.
    pub drop_when_late: bool,
}

/// Opens the stream (refusals are the user's: exit 2); what the queues drop is counted in
/// `dropped`.
pub fn open(
    source: &SourceSpec,
    options: &OpenOptions,
    interrupts: &Interrupts,
    dropped: &std::sync::Arc<std::sync::atomic::AtomicU64>,
) -> Result<Patient> {
    let tick = Some(Duration::from_millis(100));
    let idle = Duration::from_secs_f64(options.idle_s);
    let (inner, idle): (Box<dyn Read + Send>, Option<Duration>) = match source {
        SourceSpec::Tcp(addr) if options.listen => {
            let listener = TcpListener::bind(addr)
                .with_context(|| format!("SOURCE tcp://{addr}: cannot listen there"))?;
            let (stream, _) = listener
                .accept()
                .with_context(|| format!("SOURCE tcp://{addr}: accepting a client"))?;
            stream
                .set_read_timeout(tick)
                .context("a TCP read timeout")?;
            (Box::new(stream), None)
        }
        SourceSpec::Tcp(addr) => {
            let stream = TcpStream::connect(addr)
                .with_context(|| format!("SOURCE tcp://{addr}: cannot connect"))?;
            stream
                .set_read_timeout(tick)
                .context("a TCP read timeout")?;
            (Box::new(stream), None)
        }
        SourceSpec::Udp(addr) => {
            let socket = UdpSocket::bind(addr)
                .with_context(|| format!("SOURCE udp://{addr}: cannot bind there"))?;
            socket
                .set_read_timeout(tick)
                .context("a UDP read timeout")?;
            let queued = Queued::new(QueueFrom::Udp(socket), dropped.clone());
            (Box::new(queued), Some(idle))
        }
        SourceSpec::Stdin => (Box::new(std::io::stdin()), None),
        SourceSpec::File(path) => {
            let file = std::fs::File::open(path)
                .with_context(|| format!("SOURCE {}: cannot open", path.display()))?;
            (Box::new(FollowFile { file }), Some(idle))
        }
    };
    let queued = options.drop_when_late && !matches!(source, SourceSpec::Udp(_));
    let inner: Box<dyn Read + Send> = if queued {
        Box::new(Queued::new(QueueFrom::Lines(inner), dropped.clone()))
    } else {
        inner
    };
    Ok(Patient {
        inner,
        interrupts: interrupts.clone(),
        idle,
        last_data: Instant::now(),
    })
}
