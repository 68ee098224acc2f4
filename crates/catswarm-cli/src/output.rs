//! Writing the output files and stdout.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::Fatal;

/// Creates `dir` and writes each `(name, contents)` into it, each through a temporary file
/// renamed into place, so a reader never sees half a file. Returns the paths written.
pub fn write(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<Vec<PathBuf>, Fatal> {
    let fail = |p: &Path, e: std::io::Error| {
        Fatal(format!(
            "{}: cannot write: {e}; choose another --out folder",
            p.display()
        ))
    };
    std::fs::create_dir_all(dir).map_err(|e| fail(dir, e))?;
    let mut written = Vec::new();
    for (name, contents) in files {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, contents).map_err(|e| fail(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            fail(&path, e)
        })?;
        written.push(path);
    }
    Ok(written)
}

/// Removes the files `names` from `dir` where they exist: an earlier run's figures (or
/// `solution.txt`) must not sit beside a new run's report as if they were its own.
pub fn remove_stale(dir: &Path, names: &[&str]) -> Result<(), Fatal> {
    for name in names {
        let path = dir.join(name);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                return Err(Fatal(format!(
                    "{}: cannot remove an earlier run's file: {e}; choose another --out folder",
                    path.display()
                )))
            }
        }
    }
    Ok(())
}

/// Creates `dir` and checks that a file can be written there, before long work whose results
/// would go there (`bench`).
pub fn check_writable(dir: &Path) -> Result<(), Fatal> {
    let probe = dir.join(".catswarm-probe.tmp");
    std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(&probe, b""))
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            Fatal(format!(
                "{}: cannot write: {e}; choose another --out folder",
                dir.display()
            ))
        })
}

/// Prints to stdout; a closed pipe (`catswarm demo | head`) is not an error.
pub fn print(text: &str) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("catswarm: warning: cannot write to stdout: {e}");
        }
    }
}
