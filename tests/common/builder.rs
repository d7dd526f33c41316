//! One way to run the real `relay` binary in a test: a builder of its arguments, files,
//! stdin and environment, and of what the run must show. Every run is also held to what
//! no run may do: panic, overflow its stack, or end with a code other than 0, 1 or 2.
//!
//! ```ignore
//! Relay::new()
//!     .script("station S1 { a: 8000 km, mass: 1 kg }\n")
//!     .args(&["check", "mission.relay"])
//!     .stdout("ok: 1 station, 0 payloads, 0 operations\n")
//!     .code(0)
//!     .run();
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

/// What a run printed and how it ended, and the folder it ran in.
#[derive(Debug)]
pub struct Ran {
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
    /// Exit code (-1 when killed by a signal).
    pub code: i32,
    /// The working folder.
    pub dir: PathBuf,
}

impl Ran {
    /// Whether it exited 0.
    pub fn ok(&self) -> bool {
        self.code == 0
    }
}

/// A run of the binary, to be built and then [`Relay::run`].
#[must_use]
pub struct Relay {
    args: Vec<String>,
    dir: PathBuf,
    stdin: Option<Vec<u8>>,
    env: Vec<(String, String)>,
    code: Option<i32>,
    stdout: Option<String>,
    stdout_has: Vec<String>,
    stderr_has: Vec<String>,
}

/// A fresh, empty folder, unique to this process and call.
pub fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "relay_{name}_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

impl Default for Relay {
    fn default() -> Self {
        Self::new()
    }
}

impl Relay {
    /// A run in the repository's folder, without colour and with the built-in stdlib.
    pub fn new() -> Self {
        Self {
            args: Vec::new(),
            dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")),
            stdin: None,
            env: vec![("NO_COLOR".into(), "1".into())],
            code: None,
            stdout: None,
            stdout_has: Vec::new(),
            stderr_has: Vec::new(),
        }
    }

    /// Adds arguments.
    pub fn args(mut self, args: &[&str]) -> Self {
        self.args.extend(args.iter().map(|a| a.to_string()));
        self
    }

    /// Runs in `dir`.
    pub fn current_dir(mut self, dir: &Path) -> Self {
        self.dir = dir.to_path_buf();
        self
    }

    /// Writes `text` as `mission.relay` into a fresh folder and runs there.
    pub fn script(self, text: &str) -> Self {
        let dir = scratch("script");
        std::fs::write(dir.join("mission.relay"), text).unwrap();
        self.current_dir(&dir)
    }

    /// Writes another file into the run's folder.
    pub fn file(self, name: &str, text: &str) -> Self {
        std::fs::write(self.dir.join(name), text).unwrap();
        self
    }

    /// Feeds these bytes on stdin (otherwise stdin is empty).
    pub fn stdin(mut self, bytes: &[u8]) -> Self {
        self.stdin = Some(bytes.to_vec());
        self
    }

    /// Sets an environment variable.
    pub fn env(mut self, key: &str, value: &str) -> Self {
        self.env.push((key.into(), value.into()));
        self
    }

    /// The run must exit with `code`.
    pub fn code(mut self, code: i32) -> Self {
        self.code = Some(code);
        self
    }

    /// The run must print exactly `text` on stdout.
    pub fn stdout(mut self, text: &str) -> Self {
        self.stdout = Some(text.into());
        self
    }

    /// The run's stdout must contain `text`.
    pub fn stdout_has(mut self, text: &str) -> Self {
        self.stdout_has.push(text.into());
        self
    }

    /// The run's stderr must contain `text`.
    pub fn stderr_has(mut self, text: &str) -> Self {
        self.stderr_has.push(text.into());
        self
    }

    /// Runs the binary and checks every expectation.
    pub fn run(self) -> Ran {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_relay"));
        cmd.args(&self.args)
            .current_dir(&self.dir)
            .env_remove("RELAY_STDLIB")
            .stdin(if self.stdin.is_some() {
                Stdio::piped()
            } else {
                Stdio::null()
            })
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        for (k, v) in &self.env {
            cmd.env(k, v);
        }
        let mut child = cmd.spawn().expect("start relay");
        if let Some(bytes) = self.stdin.clone() {
            let mut pipe = child.stdin.take().unwrap();
            std::thread::spawn(move || {
                let _ = pipe.write_all(&bytes);
            });
        }
        let out = child.wait_with_output().unwrap();
        let ran = Ran {
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
            code: out.status.code().unwrap_or(-1),
            dir: self.dir.clone(),
        };
        let args = &self.args;
        assert!(
            !ran.stderr.contains("panicked") && !ran.stderr.contains("overflowed its stack"),
            "relay {args:?} crashed:\n{}",
            ran.stderr
        );
        assert!(
            matches!(ran.code, 0..=2),
            "relay {args:?} ended with {}:\n{}",
            ran.code,
            ran.stderr
        );
        if let Some(c) = self.code {
            assert_eq!(ran.code, c, "relay {args:?}:\n{}{}", ran.stdout, ran.stderr);
        }
        if let Some(s) = &self.stdout {
            assert_eq!(&ran.stdout, s, "relay {args:?}: stdout");
        }
        for s in &self.stdout_has {
            assert!(
                ran.stdout.contains(s.as_str()),
                "relay {args:?}: no `{s}` in\n{}",
                ran.stdout
            );
        }
        for s in &self.stderr_has {
            assert!(
                ran.stderr.contains(s.as_str()),
                "relay {args:?}: no `{s}` in\n{}",
                ran.stderr
            );
        }
        ran
    }
}

/// A script without its `expect` lines: for tests that change an example, whose
/// expectations are of the example as it is.
pub fn without_expectations(text: &str) -> String {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("expect "))
        .map(|l| format!("{l}\n"))
        .collect()
}
