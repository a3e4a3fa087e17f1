//! Runs the real `homing` binary as an unprivileged user, with its output
//! kept in files, and waits for it with a time limit.

use std::fs::{self, File};
use std::io;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::thread;
use std::time::{Duration, Instant};

/// Who a `homing` process runs as.
#[derive(Debug, Clone, Copy)]
pub struct User {
    /// User id.
    pub uid: u32,
    /// Primary group id.
    pub gid: u32,
    /// Supplementary groups (`video`, `gpio`).
    pub groups: &'static [u32],
}

/// A started `homing` process.
pub struct Homing {
    child: Child,
    out: PathBuf,
    err: PathBuf,
}

/// How a `homing` process ended.
#[derive(Debug)]
pub struct Ended {
    /// Its exit status.
    pub status: ExitStatus,
    /// What it wrote to stdout.
    pub stdout: String,
    /// What it wrote to stderr.
    pub stderr: String,
}

impl Ended {
    /// The exit code, or a description of the signal that ended it.
    pub fn code(&self) -> Result<i32, String> {
        match (self.status.code(), self.status.signal()) {
            (Some(c), _) => Ok(c),
            (_, Some(s)) => Err(format!("killed by signal {s}")),
            _ => Err("no exit status".into()),
        }
    }

    /// stderr's lines that are not progress lines (`homing: frame ...`).
    pub fn errors(&self) -> Vec<&str> {
        self.stderr
            .lines()
            .filter(|l| !l.starts_with("homing: frame "))
            .collect()
    }
}

impl Homing {
    /// Starts `homing ARGS` as `user`; `name` names its output files in /tmp.
    #[allow(
        unsafe_code,
        reason = "dropping root for the child between fork and exec needs setgroups, which std \
                  does not offer on stable"
    )]
    pub fn start(binary: &str, user: User, name: &str, args: &[&str]) -> io::Result<Homing> {
        let out = PathBuf::from(format!("/tmp/{name}.out"));
        let err = PathBuf::from(format!("/tmp/{name}.err"));
        let mut command = Command::new(binary);
        command
            .args(args)
            .stdin(Stdio::null())
            .stdout(File::create(&out)?)
            .stderr(File::create(&err)?);
        let groups: Vec<libc::gid_t> = user.groups.to_vec();
        // SAFETY: the closure runs in the child between fork and exec and only
        // makes async-signal-safe calls (setgroups, setgid, setuid) on values
        // prepared before the fork (no allocation in the child).
        unsafe {
            command.pre_exec(move || {
                if libc::setgroups(groups.len() as _, groups.as_ptr()) != 0
                    || libc::setgid(user.gid) != 0
                    || libc::setuid(user.uid) != 0
                {
                    return Err(io::Error::last_os_error());
                }
                Ok(())
            });
        }
        Ok(Homing {
            child: command.spawn()?,
            out,
            err,
        })
    }

    /// The process id.
    pub fn pid(&self) -> i32 {
        self.child.id() as i32
    }

    /// What it has written to stderr so far.
    pub fn stderr(&self) -> String {
        fs::read_to_string(&self.err).unwrap_or_default()
    }

    /// Waits until stderr has a line containing `text`.
    pub fn wait_stderr(&self, text: &str, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        while Instant::now() < end {
            if self.stderr().contains(text) {
                return true;
            }
            thread::sleep(Duration::from_millis(10));
        }
        false
    }

    /// Sends `signal`.
    #[allow(unsafe_code, reason = "kill(2) on our own child")]
    pub fn signal(&self, signal: i32) {
        // SAFETY: kill has no memory effects; the pid is our unreaped child's.
        unsafe {
            libc::kill(self.pid(), signal);
        }
    }

    /// Waits for the end, killing it after `timeout`.
    pub fn wait(mut self, timeout: Duration) -> io::Result<Ended> {
        let end = Instant::now() + timeout;
        let status = loop {
            if let Some(s) = self.child.try_wait()? {
                break s;
            }
            if Instant::now() > end {
                let _ = self.child.kill();
                let s = self.child.wait()?;
                let stderr = fs::read_to_string(&self.err).unwrap_or_default();
                return Err(io::Error::other(format!(
                    "still running after {timeout:?} (killed: {s}); stderr: {}",
                    stderr.trim_end().replace('\n', " | ")
                )));
            }
            thread::sleep(Duration::from_millis(10));
        };
        Ok(Ended {
            status,
            stdout: fs::read_to_string(&self.out).unwrap_or_default(),
            stderr: fs::read_to_string(&self.err).unwrap_or_default(),
        })
    }
}

/// Runs `homing ARGS` as `user` to its end (at most `timeout`).
pub fn run(
    binary: &str,
    user: User,
    name: &str,
    args: &[&str],
    timeout: Duration,
) -> io::Result<Ended> {
    Homing::start(binary, user, name, args)?.wait(timeout)
}
