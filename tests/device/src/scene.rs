//! The frames the feeder writes: a light 640×480 scene with a dark square,
//! encoded as the baseline YCbCr JPEG a USB webcam sends.

use homing_capture::jpeg::encode_rgb;

/// Frame width, pixels.
pub const WIDTH: usize = 640;
/// Frame height, pixels.
pub const HEIGHT: usize = 480;
/// The object's side while it is far, pixels.
const SIDE: usize = 48;
/// The side at which the object has filled enough of the frame to be reached.
const NEAR_SIDE: usize = 400;

/// Where the object is in a phase of the test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scene {
    /// Left of centre by a fifth of the frame width: the robot turns left.
    Left,
    /// In the centre: the robot drives forward.
    Centre,
    /// Right of centre by a fifth of the frame width: the robot turns right.
    Right,
    /// In the centre and growing frame by frame until it fills most of the
    /// frame: the robot arrives and stops.
    Near,
    /// Not in the frame.
    Absent,
}

impl Scene {
    /// The square's centre (x, y) and side for frame `n` of the phase, if any.
    pub fn object(self, n: u64) -> Option<(f64, f64, usize)> {
        let centre = (WIDTH as f64 / 2.0, HEIGHT as f64 / 2.0);
        let fifth = WIDTH as f64 / 5.0;
        match self {
            Scene::Left => Some((centre.0 - fifth, centre.1, SIDE)),
            Scene::Centre => Some((centre.0, centre.1, SIDE)),
            Scene::Right => Some((centre.0 + fifth, centre.1, SIDE)),
            Scene::Near => {
                // 10 % larger each frame: the approach takes about 22 frames.
                let side = SIDE as f64 * 1.1f64.powi(n.min(60) as i32);
                Some((centre.0, centre.1, (side as usize).min(NEAR_SIDE)))
            }
            Scene::Absent => None,
        }
    }

    /// Frame `n` of the phase as a JPEG.
    pub fn jpeg(self, n: u64) -> Vec<u8> {
        let mut rgb = vec![200u8; WIDTH * HEIGHT * 3];
        if let Some((cx, cy, side)) = self.object(n) {
            let x0 = (cx - side as f64 / 2.0).round() as usize;
            let y0 = (cy - side as f64 / 2.0).round() as usize;
            for y in y0..(y0 + side).min(HEIGHT) {
                let row = &mut rgb[(y * WIDTH + x0) * 3..(y * WIDTH + (x0 + side).min(WIDTH)) * 3];
                row.fill(30);
            }
        }
        let mut out = Vec::new();
        encode_rgb(&rgb, WIDTH, HEIGHT, 90, &mut out).expect("the scene is a valid RGB frame");
        out
    }
}
