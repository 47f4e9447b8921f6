//! Append-only CSV files (the time series, the extraction log): whole lines only, one write
//! per line, so a run killed at any moment leaves a readable file; on resume the file is cut
//! back to its length at the checkpoint, so no row is written twice.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{ErrorKind, Result, UnjamError};

/// An append-only CSV file.
#[derive(Debug)]
pub struct CsvLog {
    path: PathBuf,
    file: File,
    len: u64,
}

impl CsvLog {
    /// Creates `path` (it must not exist) with a header line of `columns`.
    pub fn create(path: &Path, columns: &[&str]) -> Result<Self> {
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display())))?;
        let mut log = Self {
            path: path.to_path_buf(),
            file,
            len: 0,
        };
        log.write_line(&columns.join(","))?;
        Ok(log)
    }

    /// Opens `path` for appending after cutting it back to `len` bytes (its length at a
    /// checkpoint). Its header must be `columns`: a file written by a version of unjam with
    /// other columns is refused (appending would mix two layouts in one file).
    pub fn resume(path: &Path, len: u64, columns: &[&str]) -> Result<Self> {
        let fail =
            |e: std::io::Error| UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display()));
        let mut header = String::new();
        use std::io::BufRead;
        std::io::BufReader::new(File::open(path).map_err(fail)?)
            .read_line(&mut header)
            .map_err(fail)?;
        let header = header.trim_end_matches('\n');
        if header != columns.join(",") {
            return Err(UnjamError::new(
                ErrorKind::Io,
                format!(
                    "{}: its columns are not this version's ({} here, {} in the file): the run \
                     was started by another unjam version (its code_version is in manifest.ron); \
                     resume it with that version",
                    path.display(),
                    columns.len(),
                    header.split(',').count()
                ),
            ));
        }
        let file = OpenOptions::new().write(true).open(path).map_err(fail)?;
        let have = file.metadata().map_err(fail)?.len();
        if have < len {
            return Err(UnjamError::new(
                ErrorKind::Io,
                format!(
                    "{}: {have} bytes, shorter than the {len} bytes recorded at the checkpoint",
                    path.display()
                ),
            ));
        }
        file.set_len(len).map_err(fail)?;
        let mut file = file;
        use std::io::Seek;
        file.seek(std::io::SeekFrom::End(0)).map_err(fail)?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            len,
        })
    }

    /// Appends one line (a newline is added).
    pub fn write_line(&mut self, line: &str) -> Result<()> {
        let mut s = String::with_capacity(line.len() + 1);
        s.push_str(line);
        s.push('\n');
        self.file
            .write_all(s.as_bytes())
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", self.path.display())))?;
        self.len += s.len() as u64;
        Ok(())
    }

    /// Appends one row of numbers (shortest round-trip formatting: values read back exact).
    pub fn write_row(&mut self, values: &[f64]) -> Result<()> {
        let mut s = String::new();
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            if v.is_finite() && v.fract() == 0.0 && v.abs() < 1e15 {
                s.push_str(&format!("{}", *v as i64));
            } else {
                s.push_str(&format!("{v:?}"));
            }
        }
        self.write_line(&s)
    }

    /// Bytes written so far (the length to record in a checkpoint).
    pub fn len(&self) -> u64 {
        self.len
    }

    /// True if nothing was written.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Flushes to disk.
    pub fn sync(&mut self) -> Result<()> {
        self.file
            .sync_data()
            .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", self.path.display())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resume_cuts_rows_written_after_the_checkpoint() {
        let dir = std::env::temp_dir().join(format!("unjam-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("s.csv");
        let mut a = CsvLog::create(&p, &["t", "x"]).unwrap();
        a.write_row(&[0.0, 1.5]).unwrap();
        let mark = a.len();
        a.write_row(&[1.0, 2.5]).unwrap();
        drop(a);
        let err = CsvLog::resume(&p, mark, &["t", "x", "y"]).unwrap_err();
        assert!(
            err.message.contains("not this version's"),
            "{}",
            err.message
        );
        let mut b = CsvLog::resume(&p, mark, &["t", "x"]).unwrap();
        b.write_row(&[1.0, 3.5]).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "t,x\n0,1.5\n1,3.5\n");
        assert!(CsvLog::create(&p, &["t"]).is_err(), "never overwrites");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
