//! Atomic file writes: the text goes to a temporary file beside the target, then a rename
//! replaces the target in one step, so an interrupted job leaves the old file or the new one,
//! never part of one (result files of long jobs, COLMAP output, start data, generated code).

use crate::error::Error;
use std::path::{Path, PathBuf};

/// The temporary file beside `path`: `.<file name>.<pid>.tmp`, one per process, so concurrent
/// processes (shards of one job) never write the same temporary file.
fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `text` to `path` atomically; on failure the temporary file is removed.
pub fn write_io(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = temporary(path);
    let written = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// [`write_io`] with the error naming the file.
pub fn write(path: &Path, text: &str) -> Result<(), Error> {
    write_io(path, text).map_err(|source| Error::Write {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("autocal-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("result.json");
        write(&path, "old").unwrap();
        write(&path, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("result.json")]);
        let missing = dir.join("no-such-dir").join("x.json");
        let err = write(&missing, "x").unwrap_err();
        assert!(err.to_string().starts_with("cannot write "), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
