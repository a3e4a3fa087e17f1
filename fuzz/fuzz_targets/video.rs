//! The AVI and raw MJPEG readers on any file, driven to the end and going on
//! after every error as `homing grab` does: never a panic or a hang, every
//! error one a loop can act on.
#![no_main]

use homing_capture::{CaptureError, ErrorKind, FrameSource, Video};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // A file of its own per process (the readers read files).
    let path = std::env::temp_dir().join(format!("homing-fuzz-video-{}", std::process::id()));
    std::fs::write(&path, data).unwrap();
    let Ok(mut video) = Video::open(&path) else {
        return;
    };
    let mut buf = Vec::new();
    for _ in 0..256 {
        match video.next_frame(&mut buf) {
            Ok(c) => assert_eq!(c.bytes().len(), c.info.width * c.info.height),
            Err(CaptureError::End) => return,
            Err(e) => assert!(matches!(e.kind(), ErrorKind::Skip | ErrorKind::Fatal), "{e}"),
        }
    }
});
