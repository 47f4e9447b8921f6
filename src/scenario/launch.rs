//! The start of a script run on several ranks: rank 0 picks (and on `--resume`, reads) the
//! output folder as one process would; every other rank runs the same script on the same
//! state into a private copy of it in the system's temporary folder (a fresh copy of rank 0's
//! folder on `--resume`, so that every rank continues from the same checkpoint), which it
//! removes when it finishes. Only rank 0's folder is the run's.
//!
//! Reads rank 0's output folder; writes the other ranks' private copies.

use std::path::{Path, PathBuf};

use crate::ranks::{Ranks, Transport};

/// Rank 0's `root`, on every rank (the others pass anything).
fn share_root(t: &dyn Transport, root: &Path) -> PathBuf {
    let mine: Vec<u8> = if t.rank() == 0 {
        root.to_string_lossy().into_owned().into_bytes()
    } else {
        Vec::new()
    };
    let mut counts = vec![0.0; t.size()];
    t.all_gather_f64(&[mine.len() as f64], &vec![1; t.size()], &mut counts);
    let counts: Vec<usize> = counts.iter().map(|&c| c as usize).collect();
    let mut all = vec![0u8; counts.iter().sum()];
    t.all_gather_u8(&mine, &counts, &mut all);
    PathBuf::from(String::from_utf8_lossy(&all).into_owned())
}

/// Copies folder `from` into `to` (files and sub-folders).
fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        let target = to.join(e.file_name());
        if e.file_type()?.is_dir() {
            copy_dir(&e.path(), &target)?;
        } else {
            std::fs::copy(e.path(), &target)?;
        }
    }
    Ok(())
}

/// The folder rank `ranks.rank()` writes to: `root` on rank 0 (which has made it already),
/// a private copy elsewhere, made fresh (`start` makes a new output folder; on `resume` it is a
/// copy of rank 0's). Returns after every rank has its folder, before rank 0 writes again.
pub fn rank_root(
    ranks: &Ranks,
    root: &Path,
    resume: bool,
    start: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<PathBuf, String> {
    let t = &*ranks.transport;
    let root = share_root(t, root);
    let mine = if t.rank() == 0 {
        Ok(root)
    } else {
        let private = private_root(t.rank());
        let _ = std::fs::remove_dir_all(&private);
        let made = if resume {
            copy_dir(&root, &private).map_err(|e| {
                format!(
                    "rank {}: cannot copy {} to {}: {e}",
                    t.rank(),
                    root.display(),
                    private.display()
                )
            })
        } else {
            start(&private)
        };
        made.map(|()| private)
    };
    t.barrier();
    mine
}

/// Where rank `rank` (above 0) of this job keeps its private copy.
pub fn private_root(rank: usize) -> PathBuf {
    std::env::temp_dir().join(format!("unjam-rank{rank}-{}", std::process::id()))
}

/// The ranks of this process's job, when an MPI launcher started it with more than one
/// (with the `mpi` feature); None otherwise.
pub fn start_ranks() -> Result<Option<Ranks>, String> {
    #[cfg(feature = "mpi")]
    {
        use crate::ranks::mpi::MpiRanks;
        if MpiRanks::launched() {
            let m = MpiRanks::start().ok_or("MPI did not start with serialised threading")?;
            if m.size() > 1 {
                MPI.set(std::sync::Arc::downgrade(&m)).ok();
                return Ok(Some(Ranks::new(m)));
            }
        }
    }
    Ok(None)
}

/// This process's MPI ranks, for ending the whole job after an error. A weak handle: MPI is
/// finalised when the run's last handle goes, as a clean end needs.
#[cfg(feature = "mpi")]
static MPI: std::sync::OnceLock<std::sync::Weak<crate::ranks::mpi::MpiRanks>> =
    std::sync::OnceLock::new();

/// Whether this process is an MPI rank above 0 of a decomposed run: its script's own
/// `print` and `debug` output is left to rank 0, which runs the same script.
pub fn follower() -> bool {
    #[cfg(feature = "mpi")]
    if let Some(m) = MPI.get().and_then(std::sync::Weak::upgrade) {
        return m.rank() > 0;
    }
    false
}

/// After an error on one rank of several: rank 0 says why (`message`) and ends every rank
/// with exit status `code` (the others would wait for it forever); another rank first gives
/// rank 0 a moment to say it, then says it itself. Returns in a run of one process, and
/// once the run's ranks are gone (call it while they are held).
pub fn end_ranks(message: &str, code: u8) {
    #[cfg(feature = "mpi")]
    if let Some(m) = MPI.get().and_then(std::sync::Weak::upgrade) {
        if m.rank() > 0 {
            std::thread::sleep(std::time::Duration::from_secs(3));
            eprintln!("error (rank {}): {message}", m.rank());
        } else {
            eprintln!("error: {message}");
        }
        m.abort(i32::from(code));
    }
    let _ = (message, code);
}
