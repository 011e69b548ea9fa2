//! `rig replay`: a probe record sent line by line at its own rate (or faster), to TCP, UDP or
//! standard output: a rig for `rig live`, for demos and tests.

use crate::live_source::{parse_source, SourceSpec};
use crate::{input, Failure};
use anyhow::{Context, Result};
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::path::Path;
use std::time::{Duration, Instant};

/// Runs `rig replay`: sends `probes` line by line to `to` at its own rate times `rate`.
pub fn replay(probes: &Path, to: &SourceSpec, rate: f64, listen: bool) -> Result<u64> {
    let file = std::fs::File::open(probes)
        .with_context(|| format!("{}: cannot open", probes.display()))?;
    let mut lines = BufReader::new(file);
    enum Out {
        Stream(Box<dyn Write>),
        Udp(UdpSocket, String),
    }
    let mut out = match to {
        SourceSpec::Tcp(addr) if listen => {
            let listener = TcpListener::bind(addr)
                .with_context(|| format!("--to tcp://{addr}: cannot listen there"))?;
            let (s, _) = listener.accept().context("accepting a client")?;
            Out::Stream(Box::new(std::io::BufWriter::new(s)))
        }
        SourceSpec::Tcp(addr) => {
            // The receiver may still be starting: retry for 10 s.
            let started = Instant::now();
            let s = loop {
                match TcpStream::connect(addr) {
                    Ok(s) => break s,
                    Err(_) if started.elapsed() < Duration::from_secs(10) => {
                        std::thread::sleep(Duration::from_millis(50))
                    }
                    Err(e) => {
                        return Err(anyhow::Error::new(e)
                            .context(format!("--to tcp://{addr}: cannot connect")))
                    }
                }
            };
            s.set_nodelay(true).ok();
            Out::Stream(Box::new(std::io::BufWriter::new(s)))
        }
        SourceSpec::Udp(addr) => {
            let socket = UdpSocket::bind("127.0.0.1:0").context("a UDP socket")?;
            Out::Udp(socket, addr.clone())
        }
        SourceSpec::Stdin => Out::Stream(Box::new(std::io::BufWriter::new(std::io::stdout()))),
        SourceSpec::File(p) => anyhow::bail!(
            "--to {}: allowed tcp://HOST:PORT, udp://HOST:PORT or - (standard output)",
            p.display()
        ),
    };
    let started = Instant::now();
    let mut t0 = None::<f64>;
    let mut line = Vec::with_capacity(256);
    let mut sent = 0u64;
    let mut header = true;
    loop {
        line.clear();
        if lines.read_until(b'\n', &mut line)? == 0 {
            break;
        }
        let text = String::from_utf8_lossy(&line);
        let first = text.split([',', ';', '\t']).next().unwrap_or("");
        if let (false, Ok(t)) = (header, first.trim().parse::<f64>()) {
            // Pace the line at its time (over the rate).
            let start = *t0.get_or_insert(t);
            let due = Duration::from_secs_f64(((t - start) / rate).max(0.0));
            let now = started.elapsed();
            if due > now {
                if let Out::Stream(w) = &mut out {
                    w.flush()?;
                }
                std::thread::sleep(due - now);
            }
        }
        header = false;
        match &mut out {
            Out::Stream(w) => w.write_all(&line)?,
            Out::Udp(s, addr) => {
                s.send_to(&line, addr.as_str())
                    .with_context(|| format!("--to udp://{addr}"))?;
            }
        }
        sent += 1;
    }
    if let Out::Stream(w) = &mut out {
        w.flush()?;
    }
    Ok(sent)
}

/// `rig replay` from the command line.
pub fn replay_cli(probes: &Path, to: &str, rate: f64, listen: bool) -> Result<(), Failure> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(input(anyhow::anyhow!(
            "--rate = {rate}: allowed a finite factor > 0"
        )));
    }
    let to = parse_source(to).map_err(input)?;
    if !probes.is_file() {
        return Err(input(anyhow::anyhow!("{}: no such file", probes.display())));
    }
    replay(probes, &to, rate, listen).map_err(Failure::Run)?;
    Ok(())
}
