//! File, folder and video sources on the fixtures.

use std::path::{Path, PathBuf};

use homing_capture::camera::{parse_format, CameraConfig, FormatNameError};
use homing_capture::files::{read_gray, write_pgm, Reader};
use homing_capture::{CaptureError, ErrorKind, Files, FrameSource, Source, Video};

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
        let info = video.next_frame(&mut buf).unwrap().info;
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
        let info = video.next_frame(&mut buf).unwrap().info;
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
    assert_eq!(e.kind(), ErrorKind::Skip);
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
    let first = files.next_frame(&mut buf).unwrap().info;
    assert_eq!(&buf[..64 * 48], &pgm("avi-0.pgm")[..]);
    for _ in 1..13 {
        files.next_frame(&mut buf).unwrap();
    }
    // truncated.jpg: this frame is corrupt; the source goes on (and loops).
    let e = files.next_frame(&mut buf).unwrap_err();
    assert!(matches!(e, CaptureError::Corrupt { .. }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Skip);
    assert!(e.to_string().contains("truncated.jpg"), "{e}");
    let again = files.next_frame(&mut buf).unwrap().info;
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
    assert_eq!(e.kind(), ErrorKind::Fatal);
    assert!(e.to_string().contains("nope.png"), "{e}");
    let end = files.next_frame(&mut buf).unwrap_err();
    assert!(matches!(end, CaptureError::End), "{end}");
    assert_eq!(end.kind(), ErrorKind::End);
    assert!(Files::open(Path::new("/no/such/folder"), false).is_err());
    let e = Files::new(vec![], false).err().unwrap();
    assert!(matches!(e, CaptureError::NoFiles), "{e}");
    let e = Video::open(Path::new(&format!("{DIR}frame.pgm")))
        .err()
        .unwrap();
    assert!(matches!(e, CaptureError::NotVideo { .. }), "{e}");
    assert!(e.to_string().contains("neither an AVI"), "{e}");
}

#[test]
fn a_progressive_jpeg_file_is_read_through_the_image_crate() {
    // The camera decoder refuses progressive JPEGs; the file source falls back.
    let path = PathBuf::from(format!("{DIR}layouts/progressive.jpg"));
    let mut files = Files::new(vec![path], false).unwrap();
    let mut buf = Vec::new();
    let info = files.next_frame(&mut buf).unwrap().info;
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

/// Every image fixture: PNG, JPEG (all layouts), PGM.
fn image_fixtures() -> Vec<PathBuf> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
    let mut paths: Vec<PathBuf> = [
        root.to_string(),
        format!("{root}/capture"),
        format!("{root}/capture/layouts"),
    ]
    .iter()
    .flat_map(|dir| std::fs::read_dir(dir).unwrap())
    .map(|e| e.unwrap().path())
    .filter(|p| {
        matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("png" | "jpg" | "pgm")
        )
    })
    .collect();
    paths.sort();
    paths
}

#[test]
fn the_gray_reader_and_the_file_source_agree_on_every_fixture() {
    let paths = image_fixtures();
    assert!(paths.len() >= 25, "{paths:?}");
    let mut reader = Reader::new();
    let mut reused = vec![7u8; 1 << 20];
    let mut checked = 0;
    for path in &paths {
        let name = path.display();
        let one = read_gray(path);
        let mut files = Files::new(vec![path.clone()], false).unwrap();
        let mut buf = Vec::new();
        let framed = files.next_frame(&mut buf).map(|c| c.info);
        let again = reader.read(path, &mut reused);
        if path.ends_with("truncated.jpg") {
            // Cut short: an error everywhere, never a picture filled with gray.
            for e in [
                one.err().unwrap(),
                framed.err().unwrap(),
                again.err().unwrap(),
            ] {
                assert!(e.to_string().contains("data ends after"), "{name}: {e}");
            }
            continue;
        }
        let (pixels, w, h) = one.unwrap_or_else(|e| panic!("{e}"));
        let info = framed.unwrap();
        assert_eq!((info.width, info.height), (w, h), "{name}");
        assert_eq!(pixels.len(), w * h, "{name}");
        assert_eq!(buf[..w * h], pixels[..], "{name}");
        assert_eq!(again.unwrap(), (w, h), "{name}");
        assert_eq!(reused[..w * h], pixels[..], "{name}");
        // A baseline JPEG reads as its luma, exactly as libjpeg decodes it.
        let libjpeg = path.with_extension("pgm");
        if path.extension().is_some_and(|e| e == "jpg")
            && libjpeg.exists()
            && !name.to_string().contains("progressive")
        {
            checked += 1;
            let want = image::open(&libjpeg).unwrap().into_luma8().into_raw();
            assert_eq!(pixels, want, "{name}");
        }
    }
    assert_eq!(checked, 5);
}

#[test]
fn pgm_files_are_binary_p5_with_the_header_every_reader_takes() {
    let pixels: Vec<u8> = (0..=255).cycle().take(5 * 3).collect();
    let mut out = Vec::new();
    write_pgm(&mut out, 5, 3, &pixels).unwrap();
    assert_eq!(&out[..11], b"P5\n5 3\n255\n");
    assert_eq!(&out[11..], &pixels[..]);
    // Read back through the `image` crate and our reader.
    let path = std::env::temp_dir().join(format!("homing-p5-{}.pgm", std::process::id()));
    std::fs::write(&path, &out).unwrap();
    let img = image::open(&path).unwrap().into_luma8();
    assert_eq!((img.width(), img.height()), (5, 3));
    assert_eq!(img.into_raw(), pixels);
    assert_eq!(read_gray(&path).unwrap(), (pixels.clone(), 5, 3));
    std::fs::remove_file(&path).unwrap();
    // Too few pixels for the size: refused, nothing half written.
    let mut out = Vec::new();
    assert!(write_pgm(&mut out, 5, 4, &pixels).is_err());
    assert!(out.is_empty());
}

#[test]
fn a_name_opens_the_source_it_means() {
    let config = CameraConfig::default();
    let open = |spec: &str| homing_capture::open(spec, &config, false);
    assert!(matches!(
        open(&format!("{DIR}clip.avi")),
        Ok(Source::Video(_))
    ));
    assert!(matches!(
        open(&format!("{DIR}clip.mjpeg")),
        Ok(Source::Video(_))
    ));
    assert!(matches!(
        open(&format!("{DIR}frame.jpg")),
        Ok(Source::Files(_))
    ));
    assert!(matches!(open(DIR), Ok(Source::Files(_))));
    let e = open("/dev/video-none").err().unwrap();
    assert!(matches!(e, CaptureError::NotFound { .. }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Fatal);
    // A card name no camera has: not a missing file, and it says which there are.
    let e = open("No Such Camera").err().unwrap();
    assert!(matches!(e, CaptureError::NoCamera { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with("no camera named \"No Such Camera\" (cameras here: "),
        "{e}"
    );
    let e = open(&format!("{DIR}missing.png")).err().unwrap();
    assert!(matches!(e, CaptureError::NotFound { .. }), "{e}");
}

#[test]
fn format_names_parse_to_the_codes_homing_reads() {
    assert_eq!(parse_format("YUYV"), Ok(*b"YUYV"));
    assert_eq!(parse_format("MJPG"), Ok(*b"MJPG"));
    let long = parse_format("YUYV2").unwrap_err();
    assert_eq!(long, FormatNameError::Length("YUYV2".into()));
    assert_eq!(long.to_string(), "YUYV2: a pixel format is 4 letters");
    let other = parse_format("RGB3").unwrap_err();
    assert_eq!(
        other.to_string(),
        "RGB3: homing reads GREY, YUYV, UYVY and MJPG"
    );
}

/// The fixture `name` with `edit` applied, as a temporary file.
fn edited(name: &str, edit: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let mut bytes = std::fs::read(format!("{DIR}{name}")).unwrap();
    edit(&mut bytes);
    let ext = Path::new(name).extension().unwrap().to_str().unwrap();
    let path = std::env::temp_dir().join(format!(
        "homing-edited-{}-{}.{ext}",
        std::process::id(),
        bytes.len()
    ));
    std::fs::write(&path, &bytes).unwrap();
    path
}

/// What reading `path` to the end gives: a frame number per frame, `None` per error.
fn read_all(path: &Path) -> Vec<Option<u64>> {
    let mut video = Video::open(path).unwrap();
    let mut buf = Vec::new();
    let mut got = Vec::new();
    for _ in 0..50 {
        match video.next_frame(&mut buf) {
            Ok(c) => got.push(Some(c.info.sequence)),
            Err(CaptureError::End) => return got,
            Err(e) => {
                assert_eq!(e.kind(), ErrorKind::Skip, "{e}");
                got.push(None);
            }
        }
    }
    panic!("{}: never ended: {got:?}", path.display());
}

#[test]
fn raw_mjpeg_finds_the_next_frame_after_junk_between_frames() {
    // Five bytes of junk between the second and the third frame (at 3079).
    let path = edited("clip.mjpeg", |b| {
        b.splice(3079..3079, [0x12, 0xFF, 0x00, 0xD9, 0x77]);
    });
    let got = read_all(&path);
    std::fs::remove_file(&path).unwrap();
    // One error for the junk; every frame comes out.
    assert_eq!(got.iter().filter(|g| g.is_none()).count(), 1, "{got:?}");
    assert_eq!(got.iter().flatten().count(), 5, "{got:?}");
}

#[test]
fn raw_mjpeg_recovers_the_frames_after_one_whose_table_length_lies() {
    // The third frame's first DQT (at 3099) claims 65 520 bytes: read as
    // written, it would swallow the two frames after it.
    let path = edited("clip.mjpeg", |b| {
        b[3101] = 0xFF;
        b[3102] = 0xF0;
    });
    let got = read_all(&path);
    std::fs::remove_file(&path).unwrap();
    assert_eq!(
        got.iter().flatten().count(),
        4,
        "the four intact frames come out: {got:?}"
    );
    assert!(got.iter().any(Option::is_none), "{got:?}");
}

#[test]
fn an_avi_frame_chunk_claiming_gigabytes_is_refused_before_allocating() {
    for claimed in [0x6A00_0000u32, 0xFFFF_FFFF, (64 << 20) + 1] {
        let mut avi = b"RIFF\x40\x00\x00\x00AVI LIST\x30\x00\x00\x00movi00dc".to_vec();
        avi.extend_from_slice(&claimed.to_le_bytes());
        avi.extend_from_slice(b"\xFF\xD8\xFF");
        let path =
            std::env::temp_dir().join(format!("homing-huge-{}-{claimed}.avi", std::process::id()));
        std::fs::write(&path, &avi).unwrap();
        let e = Video::open(&path)
            .unwrap()
            .next_frame(&mut Vec::new())
            .unwrap_err();
        std::fs::remove_file(&path).unwrap();
        assert!(
            e.to_string()
                .contains(&format!("claims {claimed} bytes, more than the 64 MiB")),
            "{e}"
        );
    }
    // Below the bound, a size that lies costs only what the file really has.
    let mut avi = b"RIFF\x40\x00\x00\x00AVI LIST\x30\x00\x00\x00movi00dc".to_vec();
    avi.extend_from_slice(&(60u32 << 20).to_le_bytes());
    avi.extend_from_slice(&[0u8; 100]);
    let path = std::env::temp_dir().join(format!("homing-lying-{}.avi", std::process::id()));
    std::fs::write(&path, &avi).unwrap();
    let mut jpeg = Vec::new();
    let e = Video::open(&path)
        .unwrap()
        .next_frame(&mut jpeg)
        .unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(
        e.to_string()
            .contains("the frame chunk needs 62914560 bytes, the file has 100"),
        "{e}"
    );
}

#[test]
fn a_truncated_avi_index_is_named_after_every_frame() {
    // The index (idx1, at 10652) cut in half: the five frames are whole.
    let path = edited("clip.avi", |b| b.truncate(10652 + 8 + 40));
    let mut video = Video::open(&path).unwrap();
    let mut buf = Vec::new();
    for i in 0..5 {
        assert_eq!(video.next_frame(&mut buf).unwrap().info.sequence, i);
    }
    let e = video.next_frame(&mut buf).unwrap_err();
    assert!(
        e.to_string()
            .contains("the AVI's index (idx1) is cut short: 40 of 80 bytes"),
        "{e}"
    );
    assert!(matches!(video.next_frame(&mut buf), Err(CaptureError::End)));
    std::fs::remove_file(&path).unwrap();
}
