//! What is left of a line-based output (a CSV) after a write failed half way (a full
//! disk): the file is cut back to its last whole line, so every row in it is a row the
//! run produced, and the number of those rows is returned. Nothing is thrown away that a
//! reader could use.

use std::fs::OpenOptions;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// How much of the file's end is searched at a time for the last newline.
const CHUNK_BYTES: u64 = 64 * 1024;

/// Cuts `path` after its last `\n` (a file with none becomes empty) and returns how many
/// whole lines it then holds.
pub fn keep_whole_lines(path: &Path) -> std::io::Result<u64> {
    let mut file = OpenOptions::new().read(true).write(true).open(path)?;
    let len = file.metadata()?.len();
    let mut end = len;
    let mut keep = 0;
    let mut buf = vec![0u8; CHUNK_BYTES as usize];
    while end > 0 {
        let start = end.saturating_sub(CHUNK_BYTES);
        let n = (end - start) as usize;
        file.seek(SeekFrom::Start(start))?;
        file.read_exact(&mut buf[..n])?;
        if let Some(i) = buf[..n].iter().rposition(|&b| b == b'\n') {
            keep = start + i as u64 + 1;
            break;
        }
        end = start;
    }
    if keep < len {
        file.set_len(keep)?;
    }
    file.sync_all()?;
    // Count the lines kept (the failure path only: a linear read of the file).
    file.seek(SeekFrom::Start(0))?;
    let mut lines = 0u64;
    let mut left = keep;
    while left > 0 {
        let n = left.min(CHUNK_BYTES) as usize;
        file.read_exact(&mut buf[..n])?;
        lines += buf[..n].iter().filter(|&&b| b == b'\n').count() as u64;
        left -= n as u64;
    }
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("adaptune-whole-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let p = dir.join(name);
        std::fs::write(&p, bytes).expect("write");
        p
    }

    #[test]
    fn a_row_cut_mid_way_is_dropped_and_the_whole_ones_are_counted() {
        let p = temp("cut.csv", b"t_s,q\n0,1\n0.001,2\n0.002,3.1");
        assert_eq!(keep_whole_lines(&p).expect("cut"), 3);
        assert_eq!(std::fs::read(&p).expect("read"), b"t_s,q\n0,1\n0.001,2\n");
    }

    #[test]
    fn a_whole_file_is_left_as_it_is_and_one_without_a_newline_becomes_empty() {
        let p = temp("whole.csv", b"t_s,q\n0,1\n");
        assert_eq!(keep_whole_lines(&p).expect("whole"), 2);
        assert_eq!(std::fs::read(&p).expect("read"), b"t_s,q\n0,1\n");
        let p = temp("none.csv", b"t_s,q");
        assert_eq!(keep_whole_lines(&p).expect("none"), 0);
        assert!(std::fs::read(&p).expect("read").is_empty());
    }

    #[test]
    fn the_last_newline_is_found_across_chunks() {
        let mut bytes = b"h\n".to_vec();
        bytes.extend(std::iter::repeat_n(b'x', 3 * CHUNK_BYTES as usize));
        let p = temp("long.csv", &bytes);
        assert_eq!(keep_whole_lines(&p).expect("long"), 1);
        assert_eq!(std::fs::read(&p).expect("read"), b"h\n");
    }
}
