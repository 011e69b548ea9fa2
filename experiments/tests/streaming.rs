//! `rig run` streamed: interrupts, short runs, a full disk, concurrent writers, the CSV of the
//! probe signals and a live viewer on loopback — each file read back with Rerun's own decoder.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a test may fail loudly

use re_chunk::Chunk;
use re_log_encoding::rrd::DecoderApp;
use re_log_types::LogMsg;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn rig(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rig"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("rig starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// What an entity holds on `sim_time`: its rows and its last time \[s\].
#[derive(Debug, Default, PartialEq)]
struct Rows {
    rows: usize,
    last_s: f64,
}

fn rows_in(messages: impl IntoIterator<Item = LogMsg>, entity: &str) -> Rows {
    let mut out = Rows::default();
    for msg in messages {
        let LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        if !store.is_recording() {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(arrow).unwrap();
        if chunk.entity_path().to_string() != entity || chunk.is_static() {
            continue;
        }
        out.rows += chunk.num_rows();
        if let Some(times) = chunk.timelines().get(&"sim_time".into()) {
            let last = times.times_raw().iter().copied().max().unwrap_or(0);
            out.last_s = out.last_s.max(last as f64 * 1e-9);
        }
    }
    out
}

/// A loopback port that was free a moment ago.
fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

/// A Rerun gRPC server (the viewer's own, from `re_grpc_server`) on a loopback port, listening:
/// what it receives, its port, and the runtime and handle that keep it serving.
fn viewer_on_loopback() -> (
    re_log_channel::LogReceiver,
    u16,
    (tokio::runtime::Runtime, re_grpc_server::MessageProxyHandle),
) {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let port = free_port();
    let addr: std::net::SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    let (rx, handle) = {
        let _guard = rt.enter();
        re_grpc_server::spawn_with_recv(
            addr,
            re_grpc_server::ServerOptions::default(),
            re_grpc_server::shutdown::never(),
        )
    };
    // The server listens once its task has run (a run waits 1 s for a viewer).
    let up = Instant::now();
    while std::net::TcpStream::connect(addr).is_err() {
        assert!(
            up.elapsed() < Duration::from_secs(30),
            "the server does not listen"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    (rx, port, (rt, handle))
}

/// The messages `rx` receives until none came for `quiet`.
fn drain(rx: &re_log_channel::LogReceiver, quiet: Duration) -> Vec<LogMsg> {
    let mut out = Vec::new();
    while let Ok(msg) = rx.recv_timeout(quiet) {
        if let re_log_channel::SmartMessagePayload::Msg(
            re_log_channel::DataSourceMessage::LogMsg(m),
        ) = msg.payload
        {
            out.push(m);
        }
    }
    out
}

/// Whether the layout is whole before the first data: every message of the blueprint store, and
/// the command that makes it the default, come before the first chunk of the recording other
/// than its properties.
fn layout_before_data(messages: &[LogMsg]) -> bool {
    let first_data = messages.iter().position(|m| match m {
        LogMsg::ArrowMsg(store, arrow) if store.is_recording() => {
            Chunk::from_arrow_msg(arrow)
                .unwrap()
                .entity_path()
                .to_string()
                != "/__properties"
        }
        _ => false,
    });
    let activation = messages
        .iter()
        .position(|m| matches!(m, LogMsg::BlueprintActivationCommand(c) if c.make_default));
    let last_layout = messages
        .iter()
        .rposition(|m| matches!(m, LogMsg::ArrowMsg(s, _) if !s.is_recording()));
    match (first_data, activation, last_layout) {
        (Some(data), Some(activation), Some(layout)) => layout < activation && activation < data,
        _ => false,
    }
}

/// A child process killed if the test fails before it ends, so that no run outlives its test.
struct Running(std::process::Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Decodes a recording to its end (a decode error fails the test).
fn decode(path: &Path) -> Vec<LogMsg> {
    let file = std::fs::File::open(path).unwrap();
    DecoderApp::decode_lazy(std::io::BufReader::new(file))
        .map(|m| m.expect("the recording decodes to its end"))
        .collect()
}

/// SIGINT and SIGTERM stop the run at the next step: the recording decodes to the time the
/// summary says it reached, the summary says `completed: false` and why, and the exit code is
/// 128 + the signal's number.
#[test]
fn an_interrupt_keeps_a_whole_recording_and_summary_up_to_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let text = "preset = \"bench\"\n[simulation]\nduration = 600.0\n";
    std::fs::write(dir.path().join("long.toml"), text).unwrap();
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let out = format!("{signal}.rrd");
        let child = Command::new(env!("CARGO_BIN_EXE_rig"))
            .args([
                "run",
                "long.toml",
                "--out",
                &out,
                "--csv",
                "probes.csv",
                "--quiet",
            ])
            .current_dir(dir.path())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Let it run a while: its temporary grows as it goes.
        let partial = dir.path().join(format!("{out}.{}.partial", child.id()));
        let started = Instant::now();
        while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 2_000_000 {
            assert!(started.elapsed() < Duration::from_secs(120), "no progress");
            std::thread::sleep(Duration::from_millis(20));
        }
        let killed = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("interrupted by SIG{signal}")),
            "{}",
            stderr(&o)
        );
        let summary = json(&dir.path().join(format!("{signal}.json")));
        assert_eq!(summary["completed"], false);
        assert!(summary["failure"]
            .as_str()
            .unwrap()
            .contains(&format!("interrupted by SIG{signal}")));
        let reached = summary["duration_s"].as_f64().unwrap();
        assert!(reached > 0.1 && reached < 600.0, "{reached}");
        let rows = rows_in(decode(&dir.path().join(&out)), "/signals/disc/x");
        assert_eq!(rows.rows as u64, summary["samples"].as_u64().unwrap());
        assert!(
            (rows.last_s - reached).abs() < 1e-9,
            "{rows:?} against {reached}"
        );
        // The CSV has every sample too, and no temporary is left.
        let csv = std::fs::read_to_string(dir.path().join("probes.csv")).unwrap();
        assert_eq!(csv.lines().count() - 1, rows.rows);
        let left: Vec<String> = files_in(dir.path())
            .into_iter()
            .filter(|f| f.ends_with(".partial"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
}

/// A run too short for a spectrum writes its recording and summary, with the missing figures
/// named; `rig check` passes it.
#[test]
fn a_run_shorter_than_a_spectrum_still_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("blink.toml"),
        "preset = \"bench\"\n[simulation]\nduration = 0.001\n",
    )
    .unwrap();
    let o = rig(&["check", "blink.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = rig(
        &["run", "blink.toml", "--out", "blink.rrd", "--quiet"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json(&dir.path().join("blink.json"));
    assert_eq!(summary["completed"], true);
    assert!(summary["spectrum_window_s"].is_null());
    assert!(summary["missing"][0]
        .as_str()
        .unwrap()
        .contains("at least 16 samples"));
    let rows = rows_in(decode(&dir.path().join("blink.rrd")), "/signals/disc/x");
    assert_eq!(rows.rows as u64, summary["samples"].as_u64().unwrap());
}

/// `rig check` gives the recording's size on disk and warns when it is large.
#[test]
fn check_warns_of_a_large_recording_with_its_size() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("long.toml"),
        "preset = \"bench\"\n[simulation]\nduration = 4999.0\n",
    )
    .unwrap();
    let o = rig(&["check", "long.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    // 49 990 001 samples at 400 bytes.
    assert!(text.contains("recording about 20.0 GB on disk"), "{text}");
    assert!(
        text.contains("warning: the recording will be about 20.0 GB"),
        "{text}"
    );
    std::fs::write(
        dir.path().join("short.toml"),
        "preset = \"bench\"\n[simulation]\nduration = 8.0\n",
    )
    .unwrap();
    let o = rig(&["check", "short.toml"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("recording about 32 MB on disk"), "{text}");
    assert!(!text.contains("warning: the recording"), "{text}");
}

/// Output paths that cannot be written are refused before the run: exit 2, one line, no file.
#[test]
fn unwritable_outputs_are_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    // A port nobody listens on: bound, then let go.
    let dead_viewer = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let dead_connect = format!("--connect {dead_viewer}");
    std::fs::create_dir(dir.path().join("taken.csv")).unwrap();
    for (args, words) in [
        (
            vec!["run", "--out", "missing/x.rrd", "--quiet"],
            vec!["missing/x.rrd", "does not exist"],
        ),
        (
            vec!["run", "--out", "x.rrd", "--csv", "taken.csv", "--quiet"],
            vec!["--csv taken.csv", "is a directory"],
        ),
        (
            vec!["run", "--out", "x.rrd", "--csv", "nowhere/p.csv", "--quiet"],
            vec!["--csv nowhere/p.csv", "does not exist"],
        ),
        (
            vec!["run", "--out", "x.rrd", "--csv", "p.txt", "--quiet"],
            vec!["--csv p.txt", "must end in .csv"],
        ),
        (
            vec![
                "run",
                "--out",
                "x.rrd",
                "--connect",
                "localhost:9876",
                "--quiet",
            ],
            vec!["--connect localhost:9876", "rerun+http://"],
        ),
        (
            vec![
                "run",
                "--out",
                "x.rrd",
                "--connect",
                &dead_viewer,
                "--quiet",
            ],
            vec![&dead_connect, "no viewer listens at 127.0.0.1:"],
        ),
    ] {
        let o = rig(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
        for w in words {
            assert!(stderr(&o).contains(w), "{args:?}: {}", stderr(&o));
        }
        assert_eq!(files_in(dir.path()), ["taken.csv"], "{args:?}");
    }
}

/// A full disk (a 2 MB tmpfs in a private mount namespace): "no space left on device writing
/// PATH", exit 1, and no temporary left behind.
#[test]
fn a_full_disk_is_named_and_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let small = dir.path().join("small");
    std::fs::create_dir(&small).unwrap();
    let script = format!(
        "mount -t tmpfs -o size=2m none '{small}' && cd '{small}' && \
         '{rig}' run --out full.rrd --quiet; code=$?; ls -a; exit $code",
        small = small.display(),
        rig = env!("CARGO_BIN_EXE_rig"),
    );
    let o = Command::new("unshare")
        .args(["--mount", "sh", "-c", &script])
        .output()
        .expect("unshare starts");
    let listing = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{}\n{listing}", stderr(&o));
    let path = small.join("full.rrd");
    assert!(
        stderr(&o).contains(&format!("no space left on device writing {}", "full.rrd"))
            || stderr(&o).contains(&format!(
                "no space left on device writing {}",
                path.display()
            )),
        "{}",
        stderr(&o)
    );
    let names: Vec<&str> = listing
        .lines()
        .filter(|l| *l != "." && *l != "..")
        .collect();
    assert!(names.is_empty(), "left behind: {names:?}");
}

/// Two runs of different lengths writing the same `--out`: both finish, and the recording and
/// the summary left belong to one run (the recording's last time is the summary's), both whole.
#[test]
fn two_runs_with_the_same_out_leave_a_recording_and_summary_of_one_run() {
    let dir = tempfile::tempdir().unwrap();
    for (name, duration) in [("a.toml", 0.4), ("b.toml", 0.5)] {
        std::fs::write(
            dir.path().join(name),
            format!("preset = \"bench\"\n[simulation]\nduration = {duration}\n"),
        )
        .unwrap();
    }
    for _ in 0..3 {
        let spawn = |scenario: &str| {
            Command::new(env!("CARGO_BIN_EXE_rig"))
                .args(["run", scenario, "--out", "same.rrd", "--quiet"])
                .current_dir(dir.path())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (spawn("a.toml"), spawn("b.toml"));
        for child in [a, b] {
            let o = child.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", stderr(&o));
        }
        let summary = json(&dir.path().join("same.json"));
        let rows = rows_in(decode(&dir.path().join("same.rrd")), "/signals/disc/x");
        let reached = summary["duration_s"].as_f64().unwrap();
        assert!(
            (rows.last_s - reached).abs() < 1e-9,
            "{rows:?} against {reached}"
        );
        assert_eq!(rows.rows as u64, summary["samples"].as_u64().unwrap());
    }
    assert_eq!(
        files_in(dir.path()),
        ["a.toml", "b.toml", "same.json", "same.rrd"]
    );
}

/// `--csv` writes the probe signals as the run goes; `rig analyze` reads them back and finds
/// the run's own dominant line.
#[test]
fn the_csv_of_a_run_is_a_probe_record_of_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("steady.toml"),
        "preset = \"bench\"\n[drive]\nprofile = \"constant\"\nspeed_rpm = 900.0\n\
         [simulation]\nduration = 4.0\n",
    )
    .unwrap();
    let o = rig(
        &[
            "run",
            "steady.toml",
            "--out",
            "steady.rrd",
            "--csv",
            "steady.csv",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json(&dir.path().join("steady.json"));
    let text = std::fs::read_to_string(dir.path().join("steady.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("time,x,y,z,speed_rad_s,motor_speed_rad_s,casing_contact,rub_screw_contact,keyphasor")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len() as u64, summary["samples"].as_u64().unwrap());
    // The largest radius in the CSV is the summary's, exactly (the text reads back as the f64).
    let max_r = rows.iter().map(|r| r[1].hypot(r[2])).fold(0.0, f64::max);
    assert_eq!(max_r, summary["max_orbit_radius_m"].as_f64().unwrap());
    let o = rig(
        &[
            "analyze",
            "steady.csv",
            "--out",
            "steady.analysis.rrd",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let report = json(&dir.path().join("steady.analysis.json"));
    // 1X of 900 rpm, 15 Hz: the run's dominant line (its last 2 s) and the analysis's (the
    // whole 4 s) of the same samples. Measured: 6.2e-5 Hz apart, amplitudes 3.6e-7 apart
    // (relative); tolerances 6e-4 Hz and 4e-6.
    let (f_run, a_run) = (
        summary["dominant_frequencies_hz"][0].as_f64().unwrap(),
        summary["dominant_amplitudes_m"][0].as_f64().unwrap(),
    );
    let line = &report["dominant_x"][0];
    let (f, a) = (
        line["freq_hz"].as_f64().unwrap(),
        line["amplitude_m"].as_f64().unwrap(),
    );
    assert!((f - f_run).abs() < 6e-4, "{f} against {f_run}");
    assert!((a / a_run - 1.0).abs() < 4e-6, "{a} against {a_run}");
    assert!((report["orders"]["one_x_hz"].as_f64().unwrap() - 15.0).abs() < 1e-6);
}

/// `--connect` streams to a real Rerun gRPC server on loopback while the run goes: the layout
/// arrives first, samples arrive before the run ends, and every sample of the file arrives.
#[test]
fn a_live_viewer_receives_the_run_as_it_goes() {
    let (rx, port, _server) = viewer_on_loopback();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("live.toml"),
        "preset = \"bench\"\n[simulation]\nduration = 6.0\n",
    )
    .unwrap();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let mut child = Running(
        Command::new(env!("CARGO_BIN_EXE_rig"))
            .args([
                "run",
                "live.toml",
                "--out",
                "live.rrd",
                "--connect",
                &url,
                "--quiet",
            ])
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut received = Vec::new();
    let mut while_running = 0usize;
    let mut exited = None;
    let started = Instant::now();
    loop {
        if exited.is_none() {
            exited = child.0.try_wait().unwrap();
        }
        // Once the run has ended, what is still on its way arrives within the wait.
        let wait = Duration::from_millis(if exited.is_some() { 1000 } else { 20 });
        match rx.recv_timeout(wait) {
            Ok(msg) => {
                if let re_log_channel::SmartMessagePayload::Msg(
                    re_log_channel::DataSourceMessage::LogMsg(m),
                ) = msg.payload
                {
                    if exited.is_none() && matches!(&m, LogMsg::ArrowMsg(s, _) if s.is_recording())
                    {
                        while_running += 1;
                    }
                    received.push(m);
                }
            }
            Err(_) if exited.is_some() => break,
            Err(_) => {}
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the run hangs"
        );
    }
    let status = exited.unwrap_or_else(|| child.0.wait().unwrap());
    assert!(status.success());
    assert!(
        while_running > 10,
        "{while_running} chunks before the run ended"
    );
    // The layout first: the blueprint's messages before the first data chunk.
    assert!(layout_before_data(&received));
    let summary = json(&dir.path().join("live.json"));
    let live = rows_in(received, "/signals/disc/x");
    let file = rows_in(decode(&dir.path().join("live.rrd")), "/signals/disc/x");
    assert_eq!(live, file);
    assert_eq!(live.rows as u64, summary["samples"].as_u64().unwrap());
}

/// A viewer that takes the connection and then says nothing (hung, or not a viewer at all) holds
/// up neither the run nor its files: the run warns once, ends, and its recording is whole.
#[test]
fn a_silent_viewer_is_let_go_and_the_files_are_whole() {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    // Accepts and keeps every connection, and never reads or answers.
    std::thread::spawn(move || {
        let mut held = Vec::new();
        for stream in listener.incoming().flatten() {
            held.push(stream);
        }
    });
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        "preset = \"bench\"\n[simulation]\nduration = 3.0\n",
    )
    .unwrap();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let child = Running(
        Command::new(env!("CARGO_BIN_EXE_rig"))
            .args([
                "run",
                "s.toml",
                "--out",
                "s.rrd",
                "--connect",
                &url,
                "--quiet",
            ])
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let started = Instant::now();
    let mut child = child;
    let status = loop {
        if let Some(status) = child.0.try_wait().unwrap() {
            break status;
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the run hangs on a silent viewer"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.0.stderr.take().unwrap(), &mut err).unwrap();
    assert!(status.success(), "{err}");
    assert_eq!(err.matches("stopped answering").count(), 1, "{err}");
    assert!(err.contains(&url), "{err}");
    let summary = json(&dir.path().join("s.json"));
    assert_eq!(summary["completed"], true);
    let file = rows_in(decode(&dir.path().join("s.rrd")), "/signals/disc/x");
    assert_eq!(file.rows as u64, summary["samples"].as_u64().unwrap());
    assert_eq!(files_in(dir.path()), ["s.json", "s.rrd", "s.toml"]);
}

/// `rig analyze --connect` sends the analysis's recording to a running viewer as well as to its
/// file: the same probe rows arrive in both.
#[test]
fn an_analysis_goes_to_a_live_viewer_too() {
    let (rx, port, _server) = viewer_on_loopback();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.toml"),
        "preset = \"bench\"\n[drive]\nprofile = \"constant\"\nspeed_rpm = 900.0\n\
         [simulation]\nduration = 2.0\n",
    )
    .unwrap();
    let o = rig(
        &[
            "run", "p.toml", "--out", "p.rrd", "--csv", "p.csv", "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let o = rig(
        &[
            "analyze",
            "p.csv",
            "--out",
            "a.rrd",
            "--connect",
            &url,
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let live = rows_in(drain(&rx, Duration::from_secs(2)), "/signals/probe/x");
    let file = rows_in(decode(&dir.path().join("a.rrd")), "/signals/probe/x");
    assert!(file.rows > 100, "{file:?}");
    assert_eq!(live, file);
}

/// A recording opens in the viewer under its name and in its own layout: its store is announced
/// once, first, with its properties (the name); the layout's messages all come before the command
/// that makes it the application's default. (A stream made buffered and given its sinks later
/// announced the store twice and lost the properties, and the viewer fell back to its own
/// layout.)
#[test]
fn a_recording_opens_with_its_name_and_layout() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("n.toml"),
        "preset = \"bench\"\n[simulation]\nduration = 1.0\n",
    )
    .unwrap();
    let o = rig(&["run", "n.toml", "--out", "n.rrd", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let messages = decode(&dir.path().join("n.rrd"));
    assert!(
        matches!(&messages[0], LogMsg::SetStoreInfo(s) if s.info.store_id.is_recording()),
        "the first message announces the recording"
    );
    let announced = messages
        .iter()
        .filter(|m| matches!(m, LogMsg::SetStoreInfo(s) if s.info.store_id.is_recording()))
        .count();
    assert_eq!(announced, 1);
    let named = messages.iter().any(|m| match m {
        LogMsg::ArrowMsg(store, arrow) if store.is_recording() => {
            let chunk = Chunk::from_arrow_msg(arrow).unwrap();
            chunk.entity_path().to_string() == "/__properties"
                && chunk
                    .components()
                    .keys()
                    .any(|c| c.to_string().contains("RecordingInfo:name"))
        }
        _ => false,
    });
    assert!(named, "the recording's name is in its properties");
    assert!(layout_before_data(&messages));
}
