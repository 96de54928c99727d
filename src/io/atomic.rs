//! Atomic file writes, the one way perinet writes a file: the bytes go to a temporary file in
//! the same folder, which is then renamed over the target, so a reader (ParaView watching a
//! running simulation, a study resuming) never sees a half-written file and a failed write
//! leaves nothing behind.

use crate::error::{Error, Result};
use std::fs::{self, OpenOptions};
use std::io::{BufWriter, Write};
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
    write_with(path, |w| w.write_all(bytes).map_err(|e| Error::io(path, e)))
}

/// Writes to `path` atomically what `fill` writes into the (buffered) temporary file, so a
/// large file streams to disk instead of being built in memory first. An error from `fill`
/// leaves nothing behind, as any other.
pub fn write_with(path: &Path, fill: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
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
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&guard.path)
        .map_err(|e| Error::io(path, e))?;
    let mut w = BufWriter::new(file);
    fill(&mut w)?;
    let result = (|| -> std::io::Result<()> {
        let f = w.into_inner().map_err(|e| e.into_error())?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A streamed write lands whole under the target's name; a fill that fails leaves
    /// neither the target nor a temporary file behind.
    #[test]
    fn streamed_write_is_whole_or_absent() {
        let dir = std::env::temp_dir().join(format!("perinet-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).expect("a scratch folder");
        let ok = dir.join("ok.txt");
        write_with(&ok, |w| {
            for k in 0..10_000 {
                writeln!(w, "line {k}").map_err(|e| Error::io(&ok, e))?;
            }
            Ok(())
        })
        .expect("written");
        let text = fs::read_to_string(&ok).expect("readable");
        assert_eq!(text.lines().count(), 10_000);
        assert_eq!(text.lines().last(), Some("line 9999"));
        let bad = dir.join("bad.txt");
        let err = write_with(&bad, |w| {
            w.write_all(b"half a file")
                .map_err(|e| Error::io(&bad, e))?;
            Err(Error::io(&bad, std::io::Error::other("the fill failed")))
        });
        assert!(err.is_err());
        assert!(!bad.exists());
        let left: Vec<_> = fs::read_dir(&dir)
            .expect("listable")
            .map(|e| e.expect("an entry").file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("ok.txt")]);
        fs::remove_dir_all(&dir).expect("removed");
    }
}
