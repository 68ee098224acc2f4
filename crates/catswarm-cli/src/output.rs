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

/// Prints to stdout; a closed pipe (`catswarm demo | head`) is not an error.
pub fn print(text: &str) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("catswarm: warning: cannot write to stdout: {e}");
        }
    }
}
