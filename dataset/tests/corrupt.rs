//! Corrupt or foreign files give errors that name the file and the problem.

use trafficloop_dataset::{DatasetError, Window, av1, av2, native, synthetic};

#[test]
fn flipped_byte_in_a_shard_is_a_checksum_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("train.tlshard");
    native::write_shard(&path, &synthetic::synthetic_scenes(2, Window::AV1)).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    for at in [bytes.len() / 2, 13] {
        let mut b = bytes.clone();
        b[at] ^= 0x40;
        std::fs::write(&path, &b).unwrap();
        let err = native::read_shard(&path).unwrap_err();
        assert!(
            matches!(err, DatasetError::Checksum { .. }),
            "byte {at}: {err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains("train.tlshard") && msg.contains("checksum"),
            "{msg}"
        );
    }
    // Truncation is reported as such.
    bytes.truncate(bytes.len() - 7);
    std::fs::write(&path, &bytes).unwrap();
    let msg = native::read_shard(&path).unwrap_err().to_string();
    assert!(
        msg.contains("truncated") && msg.contains("train.tlshard"),
        "{msg}"
    );
}

#[test]
fn a_shard_of_another_version_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.tlshard");
    native::write_shard(&path, &synthetic::synthetic_scenes(1, Window::AV1)).unwrap();
    let mut b = std::fs::read(&path).unwrap();
    b[8..12].copy_from_slice(&7u32.to_le_bytes());
    // Re-seal the checksum so only the version is wrong.
    let crc = crc32_reseal(&b);
    b[28..32].copy_from_slice(&crc.to_le_bytes());
    std::fs::write(&path, &b).unwrap();
    let err = native::read_shard(&path).unwrap_err();
    assert!(
        matches!(
            err,
            DatasetError::Version {
                found: 7,
                expected: 1,
                ..
            }
        ),
        "{err:?}"
    );
}

fn crc32_reseal(b: &[u8]) -> u32 {
    // The same CRC32 (IEEE) the shard uses, computed bitwise here so the test
    // does not share code with the writer.
    let mut crc = 0xFFFF_FFFFu32;
    for &byte in b[..28].iter().chain(&b[32..]) {
        crc ^= byte as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn foreign_files_are_named_in_av2_and_av1_errors() {
    let dir = tempfile::tempdir().unwrap();
    let scene = synthetic::synthetic_scenes(1, Window::AV2).remove(0);
    let folder = av2::write_scene(dir.path(), &scene).unwrap();
    let parquet = folder.join(av2::scenario_file(&scene.id));
    std::fs::write(&parquet, b"PAR1 but not really").unwrap();
    let msg = av2::read_scenario_dir(&folder).unwrap_err().to_string();
    assert!(
        msg.contains(&av2::scenario_file(&scene.id)) && msg.contains("parquet"),
        "{msg}"
    );

    let map = folder.join(av2::map_file(&scene.id));
    std::fs::write(&map, br#"{"lane_segments": {}}"#).unwrap();
    let msg = av2::read_map(&map, "x").unwrap_err().to_string();
    assert!(
        msg.contains(&av2::map_file(&scene.id)) && msg.contains("drivable_areas"),
        "{msg}"
    );

    let csv = dir.path().join("1.csv");
    std::fs::write(&csv, "TIMESTAMP,TRACK_ID,X\n0.0,a,1.0\n").unwrap();
    let msg = av1::read_csv(&csv, 20).unwrap_err().to_string();
    assert!(
        msg.contains("1.csv") && msg.contains("Argoverse 1"),
        "{msg}"
    );
}
