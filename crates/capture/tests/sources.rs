//! File, folder and video sources on the fixtures.

use std::path::{Path, PathBuf};

use homing_capture::{CaptureError, Files, FrameSource, Video};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/capture/");

fn pgm(name: &str) -> Vec<u8> {
    image::open(format!("{DIR}{name}"))
        .unwrap()
        .into_luma8()
        .into_raw()
}

#[test]
fn raw_mjpeg_gives_every_frame_then_ends() {
    let mut video = Video::open(Path::new(&format!("{DIR}clip.mjpeg"))).unwrap();
    let mut buf = Vec::new();
    for i in 0..5 {
        let info = video.next_frame(&mut buf).unwrap();
        assert_eq!(
            (info.sequence, info.width, info.height, info.dropped),
            (i, 64, 48, 0)
        );
        assert_eq!(buf[..64 * 48], pgm(&format!("clip-{i}.pgm")), "frame {i}");
    }
    assert!(matches!(video.next_frame(&mut buf), Err(CaptureError::End)));
}

#[test]
fn avi_from_opencv_gives_every_frame_with_its_time() {
    let mut video = Video::open(Path::new(&format!("{DIR}clip.avi"))).unwrap();
    let mut buf = Vec::new();
    for i in 0..5u64 {
        let info = video.next_frame(&mut buf).unwrap();
        assert_eq!((info.sequence, info.width, info.height), (i, 64, 48));
        // 10 fps in the AVI header.
        assert_eq!(info.timestamp.as_millis(), 100 * i as u128);
        assert_eq!(buf[..64 * 48], pgm(&format!("avi-{i}.pgm")), "frame {i}");
    }
    assert!(matches!(video.next_frame(&mut buf), Err(CaptureError::End)));
}

#[test]
fn a_truncated_video_gives_its_whole_frames_then_a_corrupt_one() {
    let bytes = std::fs::read(format!("{DIR}clip.mjpeg")).unwrap();
    let path = std::env::temp_dir().join(format!("homing-truncated-{}.mjpeg", std::process::id()));
    std::fs::write(&path, &bytes[..bytes.len() - 300]).unwrap();
    let mut video = Video::open(&path).unwrap();
    let mut buf = Vec::new();
    for _ in 0..4 {
        video.next_frame(&mut buf).unwrap();
    }
    let e = video.next_frame(&mut buf).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(e, CaptureError::Corrupt { .. }), "{e}");
    assert!(e.to_string().contains("frame 4"), "{e}");
}

#[test]
fn a_folder_is_read_in_name_order_and_loops() {
    let mut files = Files::open(Path::new(DIR), true).unwrap();
    let names: Vec<String> = files
        .paths()
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "avi-0.pgm",
            "avi-1.pgm",
            "avi-2.pgm",
            "avi-3.pgm",
            "avi-4.pgm",
            "clip-0.pgm",
            "clip-1.pgm",
            "clip-2.pgm",
            "clip-3.pgm",
            "clip-4.pgm",
            "frame.jpg",
            "frame.pgm",
            "nodht.jpg",
            "truncated.jpg"
        ]
    );
    let mut buf = Vec::new();
    let first = files.next_frame(&mut buf).unwrap();
    assert_eq!(&buf[..64 * 48], &pgm("avi-0.pgm")[..]);
    for _ in 1..13 {
        files.next_frame(&mut buf).unwrap();
    }
    // truncated.jpg: this frame is corrupt; the source goes on (and loops).
    let e = files.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Corrupt { .. }), "{e}");
    assert!(e.to_string().contains("truncated.jpg"), "{e}");
    let again = files.next_frame(&mut buf).unwrap();
    assert_eq!(again.sequence, first.sequence + 14);
    assert_eq!(&buf[..64 * 48], &pgm("avi-0.pgm")[..]);
}

#[test]
fn a_list_ends_without_looping_and_missing_files_are_named() {
    let list = vec![
        PathBuf::from(format!("{DIR}frame.jpg")),
        PathBuf::from(format!("{DIR}nope.png")),
    ];
    let mut files = Files::new(list, false).unwrap();
    let mut buf = Vec::new();
    files.next_frame(&mut buf).unwrap();
    let e = files.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::NotFound { .. }), "{e}");
    assert!(e.to_string().contains("nope.png"), "{e}");
    assert!(matches!(files.next_frame(&mut buf), Err(CaptureError::End)));
    assert!(Files::open(Path::new("/no/such/folder"), false).is_err());
    let e = Video::open(Path::new(&format!("{DIR}frame.pgm")))
        .err()
        .unwrap();
    assert!(matches!(e, CaptureError::Unsupported { .. }), "{e}");
}

#[test]
fn a_progressive_jpeg_file_is_read_through_the_image_crate() {
    // The camera decoder refuses progressive JPEGs; the file source falls back.
    let path = PathBuf::from(format!("{DIR}layouts/progressive.jpg"));
    let mut files = Files::new(vec![path], false).unwrap();
    let mut buf = Vec::new();
    let info = files.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (64, 48));
    // Decoded to RGB (chroma upsampled) and back to BT.601 gray, against
    // libjpeg's luma: close, not equal.
    let want = pgm("layouts/progressive.pgm");
    let diff: Vec<u8> = buf[..64 * 48]
        .iter()
        .zip(&want)
        .map(|(a, b)| a.abs_diff(*b))
        .collect();
    let mean = diff.iter().map(|&d| f64::from(d)).sum::<f64>() / diff.len() as f64;
    let worst = diff.iter().max().copied().unwrap_or(0);
    assert!(mean < 1.0 && worst <= 12, "mean {mean}, worst {worst}");
}
