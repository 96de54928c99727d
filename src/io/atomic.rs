//! Atomic file writes, the one way perinet writes a file: the bytes go to a temporary file in
//! the same folder, which is then renamed over the target, so a reader (ParaView watching a
//! running simulation, a study resuming) never sees a half-written file and a failed write
//! leaves nothing behind.

use crate::error::{Error, Result};
use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Removes the temporary file unless the rename succeeded, so that no error path (including
/// a panic) leaves debris in the output folder.
struct TempGuard {
    path: PathBuf,
    armed: bool,
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Same directory as the target so the rename cannot cross filesystems; pid + counter
    // keep concurrent writers (threads or processes) apart.
    let tmp = path.with_file_name(format!(
        ".{name}.{}-{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let mut guard = TempGuard {
        path: tmp,
        armed: true,
    };
    let result = (|| -> std::io::Result<()> {
        let mut f = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&guard.path)?;
        f.write_all(bytes)?;
        // Without this a crash shortly after the rename can leave a truncated file under the
        // final name on filesystems with delayed allocation.
        f.sync_all()?;
        drop(f);
        fs::rename(&guard.path, path)
    })();
    match result {
        Ok(()) => {
            guard.armed = false;
            Ok(())
        }
        Err(e) => Err(Error::io(path, e)),
    }
}
