//! Capture's integration tests, in one binary: the camera's buffer handling and
//! state machine against a fake driver, decoding against OpenCV's fixtures, and
//! the file, folder and video sources.

mod camera;
mod decode;
mod encode;
mod sources;
