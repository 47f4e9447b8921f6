//! Reading a table that may be stored compressed: `NAME.csv`, or `NAME.csv.gz` beside it where
//! the plain file is absent (committed result folders keep their long tables gzipped, see
//! `tools/collect-results.sh`). Reads the file; writes nothing.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use flate2::read::MultiGzDecoder;

/// `path` with `.gz` appended (`series.csv` → `series.csv.gz`).
pub fn gz_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_os_string();
    name.push(".gz");
    PathBuf::from(name)
}

/// Whether `path` or its gzipped copy exists.
pub fn table_exists(path: &Path) -> bool {
    path.exists() || gz_path(path).exists()
}

/// Opens `path`, or decompresses `path.gz` while reading where `path` is absent. The error of
/// a missing table names the plain path.
pub fn open_table(path: &Path) -> std::io::Result<Box<dyn Read>> {
    match File::open(path) {
        Ok(f) => Ok(Box::new(BufReader::new(f))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => match File::open(gz_path(path)) {
            Ok(f) => Ok(Box::new(MultiGzDecoder::new(BufReader::new(f)))),
            Err(g) if g.kind() == std::io::ErrorKind::NotFound => Err(e),
            Err(g) => Err(g),
        },
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::{Compression, write::GzEncoder};
    use std::io::Write;

    fn read_all(path: &Path) -> std::io::Result<String> {
        let mut s = String::new();
        open_table(path)?.read_to_string(&mut s)?;
        Ok(s)
    }

    #[test]
    fn reads_the_plain_file_else_the_gzipped_one_else_names_the_plain_path() {
        let dir = std::env::temp_dir().join(format!("unjam-gz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let plain = dir.join("series.csv");
        let text = "time_s,n\n0.0,1\n0.5,2\n";
        let mut enc = GzEncoder::new(Vec::new(), Compression::best());
        enc.write_all(text.as_bytes()).unwrap();
        std::fs::write(gz_path(&plain), enc.finish().unwrap()).unwrap();
        assert!(table_exists(&plain));
        assert_eq!(read_all(&plain).unwrap(), text);
        // The plain file, where both exist, wins.
        std::fs::write(&plain, "time_s\n1\n").unwrap();
        assert_eq!(read_all(&plain).unwrap(), "time_s\n1\n");
        std::fs::remove_file(&plain).unwrap();
        std::fs::remove_file(gz_path(&plain)).unwrap();
        assert!(!table_exists(&plain));
        let e = open_table(&plain)
            .err()
            .expect("a missing table is an error");
        assert_eq!(e.kind(), std::io::ErrorKind::NotFound);
        std::fs::remove_dir_all(&dir).ok();
    }
}
