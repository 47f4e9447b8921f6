//! The lock of a run: `.<run name>.lock` in the output folder, created exclusively by the
//! process that executes the run and removed when it ends, so that two processes never write
//! into the same run folder. It holds the holder's process id and host; a lock whose process
//! is gone (a killed run) is taken over. Reads and writes that one file.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{ErrorKind, Result, UnjamError};

/// A held lock; dropping it removes the file.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "unknown host".into())
}

/// Whether process `pid` runs on this machine. A zombie (ended, not yet reaped: what a
/// killed MPI rank's partner becomes in a container whose first process reaps nothing) does
/// not: its state, the field after the command's closing parenthesis in `/proc/<pid>/stat`,
/// is `Z` (or `X`, dead).
fn alive(pid: u32) -> bool {
    let Ok(stat) = std::fs::read_to_string(Path::new("/proc").join(pid.to_string()).join("stat"))
    else {
        return false;
    };
    let state = stat
        .rfind(')')
        .and_then(|i| stat[i + 1..].split_whitespace().next());
    !matches!(state, Some("Z" | "X"))
}

impl RunLock {
    /// Takes the lock of run `name` in `root`, or says who holds it.
    pub fn take(root: &Path, name: &str) -> Result<Self> {
        let path = root.join(format!(".{name}.lock"));
        let me = format!("{} {}", std::process::id(), host());
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    f.write_all(me.as_bytes()).map_err(|e| {
                        UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display()))
                    })?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let mut parts = holder.split_whitespace();
                    let pid: Option<u32> = parts.next().and_then(|p| p.parse().ok());
                    let their_host = parts.collect::<Vec<_>>().join(" ");
                    let stale = their_host == host() && pid.is_none_or(|p| !alive(p));
                    if !stale {
                        return Err(UnjamError::new(
                            ErrorKind::Io,
                            format!(
                                "run `{name}` in {} is in use by process {} on {}; wait for it to \
                                 finish or stop it (if that process is gone, delete {})",
                                root.display(),
                                pid.map_or("?".to_string(), |p| p.to_string()),
                                if their_host.is_empty() {
                                    "an unknown host"
                                } else {
                                    &their_host
                                },
                                path.display()
                            ),
                        ));
                    }
                    // Left by a process that was killed: take it over.
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => {
                    return Err(UnjamError::new(
                        ErrorKind::Io,
                        format!("{}: cannot take the run's lock: {e}", path.display()),
                    ));
                }
            }
        }
        Err(UnjamError::new(
            ErrorKind::Io,
            format!(
                "{}: another process took the lock at the same moment",
                path.display()
            ),
        ))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_is_refused_naming_its_holder_and_a_stale_one_is_taken_over() {
        let root = std::env::temp_dir().join(format!("unjam-lock-{}", std::process::id()));
        std::fs::create_dir_all(&root).unwrap();
        let held = RunLock::take(&root, "a").unwrap();
        let e = RunLock::take(&root, "a").unwrap_err();
        assert!(e.message.contains(&std::process::id().to_string()), "{e}");
        assert!(e.message.contains("in use"), "{e}");
        drop(held);
        // A lock left by a process that no longer exists (pid beyond any real one).
        std::fs::write(root.join(".b.lock"), format!("4294967295 {}", host())).unwrap();
        let _taken = RunLock::take(&root, "b").unwrap();
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn a_zombie_holds_no_lock() {
        // A child that has ended but is not reaped yet: /proc still lists it.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        let mut gone = false;
        for _ in 0..500 {
            if !alive(pid) {
                gone = true;
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        assert!(gone, "process {pid} still counts as running after it ended");
        assert!(alive(std::process::id()), "this process counts as gone");
        child.wait().unwrap();
    }
}
