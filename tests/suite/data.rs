//! The shipped data and reading it: `data/` holds the CMU clips gzipped,
//! their decompressed bytes are the originals (the SHA-256 list in
//! `data/README.md`), gzip is read by its magic bytes under any name with the
//! decompressed text's line numbers, broken gzip is a clear error, and `-o
//! *.gz` writes gzip.

use std::io::Write;
use std::path::Path;

use crate::util::*;
use flate2::Compression;
use flate2::write::GzEncoder;
use mocap_interp::formats::{read_amc, read_asf, read_file};
use sha2::{Digest, Sha256};

/// `(sha256, original name)` pairs from the list in `data/README.md`.
fn listed_hashes() -> Vec<(String, String)> {
    let readme = std::fs::read_to_string(data_file("README.md")).unwrap();
    readme
        .lines()
        .filter_map(|line| {
            let (hash, name) = line.split_once("  ")?;
            (hash.len() == 64 && hash.bytes().all(|b| b.is_ascii_hexdigit()))
                .then(|| (hash.to_string(), name.trim().to_string()))
        })
        .collect()
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut encoder = GzEncoder::new(Vec::new(), Compression::default());
    encoder.write_all(bytes).unwrap();
    encoder.finish().unwrap()
}

#[test]
fn every_shipped_clip_decompresses_to_the_original_bytes() {
    let listed = listed_hashes();
    assert_eq!(listed.len(), 8, "data/README.md lists the eight clips");
    for (hash, name) in &listed {
        let bytes = read_file(&data_file(&format!("{name}.gz"))).unwrap();
        let actual = format!("{:x}", Sha256::digest(&bytes));
        assert_eq!(&actual, hash, "{name}.gz decompressed");
    }
    let mut shipped: Vec<String> = std::fs::read_dir(data_dir())
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name != "README.md")
        .collect();
    shipped.sort();
    let mut expected: Vec<String> = listed
        .iter()
        .map(|(_, name)| format!("{name}.gz"))
        .collect();
    expected.sort();
    assert_eq!(shipped, expected, "data/ holds exactly the listed clips");
}

#[test]
fn the_shipped_data_is_small_in_git() {
    let total: u64 = std::fs::read_dir(data_dir())
        .unwrap()
        .map(|entry| entry.unwrap().metadata().unwrap().len())
        .sum();
    assert!(total <= 5_000_000, "data/ weighs {total} bytes");
}

#[test]
fn gzip_is_found_by_its_magic_bytes_whatever_the_name() {
    let dir = tempfile::tempdir().unwrap();
    let plain_asf = data_text("09-run.asf.gz");
    let plain_amc = data_text("09_06-run.amc.gz");
    // Gzipped data under plain names, and plain text under a .gz name.
    let asf = dir.path().join("run.asf");
    let amc = dir.path().join("run.amc");
    let text_named_gz = dir.path().join("run-text.amc.gz");
    std::fs::write(&asf, gzip(plain_asf.as_bytes())).unwrap();
    std::fs::write(&amc, gzip(plain_amc.as_bytes())).unwrap();
    std::fs::write(&text_named_gz, &plain_amc).unwrap();
    let skeleton = read_asf(&asf).unwrap();
    let from_gzip = read_amc(&amc, &skeleton).unwrap();
    let from_text = read_amc(&text_named_gz, &skeleton).unwrap();
    let (_, shipped) = read_cmu(3);
    assert_eq!(from_gzip, shipped);
    assert_eq!(from_text, shipped);
}

#[test]
fn concatenated_gzip_members_are_read_whole() {
    let dir = tempfile::tempdir().unwrap();
    let text = data_text("09_06-run.amc.gz");
    let (head, tail) = text.split_at(text.len() / 2);
    let mut bytes = gzip(head.as_bytes());
    bytes.extend(gzip(tail.as_bytes()));
    let path = dir.path().join("two-members.amc.gz");
    std::fs::write(&path, bytes).unwrap();
    assert_eq!(read_file(&path).unwrap(), text.as_bytes());
}

#[test]
fn errors_in_gzipped_files_name_the_decompressed_line() {
    let dir = tempfile::tempdir().unwrap();
    let skeleton = read_asf(data_file("09-run.asf.gz")).unwrap();
    let text = data_text("09_06-run.amc.gz");
    // The fifth frame's lfemur line loses a value.
    let at = text
        .lines()
        .enumerate()
        .filter(|(_, line)| line.starts_with("lfemur "))
        .nth(4)
        .unwrap()
        .0;
    let broken: String = text
        .lines()
        .enumerate()
        .map(|(index, line)| match index == at {
            true => "lfemur 1 2\n".to_string(),
            false => format!("{line}\n"),
        })
        .collect();
    let path = dir.path().join("broken.amc.gz");
    std::fs::write(&path, gzip(broken.as_bytes())).unwrap();
    let error = read_amc(&path, &skeleton).unwrap_err();
    assert_eq!(
        error.to_string(),
        format!(
            "{}:{}: bone 'lfemur' needs 3 values, found 2",
            path.display(),
            at + 1
        )
    );
}

#[test]
fn corrupt_and_truncated_gzip_are_clear_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let compressed = std::fs::read(data_file("09_06-run.amc.gz")).unwrap();
    let skeleton = read_asf(data_file("09-run.asf.gz")).unwrap();

    let truncated = dir.path().join("truncated.amc.gz");
    std::fs::write(&truncated, &compressed[..compressed.len() / 2]).unwrap();
    let error = read_amc(&truncated, &skeleton).unwrap_err().to_string();
    assert_eq!(
        error,
        format!(
            "{}: the gzip data ends early (the file is truncated)",
            truncated.display()
        )
    );

    let mut flipped = compressed.clone();
    let middle = flipped.len() / 2;
    for byte in &mut flipped[middle..middle + 64] {
        *byte ^= 0x5a;
    }
    // The right length but a wrong checksum: every byte decompresses, the
    // trailer disagrees.
    let mut bad_crc = compressed.clone();
    let at = bad_crc.len() - 8;
    bad_crc[at] ^= 0xff;
    for (name, bytes) in [("corrupt.amc.gz", flipped), ("crc.amc.gz", bad_crc)] {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let error = read_amc(&path, &skeleton).unwrap_err().to_string();
        assert!(
            error.starts_with(&format!("{}: the gzip data is corrupt", path.display())),
            "{error}"
        );
    }

    // Only the magic bytes.
    let stub = dir.path().join("stub.asf.gz");
    std::fs::write(&stub, [0x1f, 0x8b]).unwrap();
    let error = read_asf(&stub).unwrap_err().to_string();
    assert!(error.starts_with(&stub.display().to_string()), "{error}");
}

#[test]
fn interpolate_writes_gzip_when_the_output_ends_in_gz() {
    let dir = Dir::new();
    let (asf, amc) = cmu_files(3);
    let plain = dir.join("out.amc");
    let compressed = dir.join("out.amc.gz");
    for out in [&plain, &compressed] {
        TestCommand::on_motion("interpolate", &asf, &amc, &["b", "q", "10", path_str(out)])
            .succeeds();
    }
    let gz_bytes = std::fs::read(&compressed).unwrap();
    assert_eq!(&gz_bytes[..2], &[0x1f, 0x8b], "the .gz output is gzip");
    assert_eq!(
        read_file(&compressed).unwrap(),
        std::fs::read(&plain).unwrap()
    );
    assert!(gz_bytes.len() * 2 < std::fs::metadata(&plain).unwrap().len() as usize);
}

#[test]
fn nothing_in_the_project_reads_the_shared_folder() {
    // The data ships with the repository; tests, benchmarks, scripts and the
    // spec must not reach for a sibling folder that users do not have.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut offenders = Vec::new();
    for folder in ["src", "tests", "benches", "scripts", ".ci"] {
        visit(&root.join(folder), &mut |path| {
            if path.ends_with("tests/suite/data.rs") {
                return;
            }
            if let Ok(text) = std::fs::read_to_string(path)
                && (text.contains("../shared") || text.contains("MOCAP_SOURCE"))
            {
                offenders.push(path.display().to_string());
            }
        });
    }
    for file in ["report.toml", "README.md"] {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        if text.contains("../shared/mocap") || text.contains("MOCAP_SOURCE") {
            offenders.push(file.to_string());
        }
    }
    assert!(offenders.is_empty(), "{offenders:?}");
}

fn visit(path: &Path, on_file: &mut dyn FnMut(&Path)) {
    if path.is_dir() {
        for entry in std::fs::read_dir(path).unwrap() {
            visit(&entry.unwrap().path(), on_file);
        }
    } else {
        on_file(path);
    }
}
