//! Drawing a detection onto an image so a person can see what was found.

use crate::load::GrayImage;
use homing_core::Detection;
use homing_robot::draw::{cross, outline};
use image::{Rgb, RgbImage};

const WINDOW: Rgb<u8> = Rgb([0, 200, 0]);
const BBOX: Rgb<u8> = Rgb([230, 0, 0]);
const CENTROID: Rgb<u8> = Rgb([255, 200, 0]);

/// The image in colour with the window (green), the bright pixels' bounding
/// box (red) and the centroid (a yellow cross) drawn on it.
pub fn draw(img: &GrayImage, found: Option<&Detection>) -> RgbImage {
    let mut out = RgbImage::from_fn(img.width as u32, img.height as u32, |x, y| {
        let v = img.data[y as usize * img.width + x as usize];
        Rgb([v, v, v])
    });
    if let Some(d) = found {
        outline(&mut out, d.window, WINDOW);
        outline(&mut out, d.bbox, BBOX);
        cross(&mut out, d.centroid_x, d.centroid_y, CENTROID);
    }
    out
}
