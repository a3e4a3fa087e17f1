//! Drawing a detection onto an image so a person can see what was found.

use crate::load::GrayImage;
use homing_core::{Detection, Rect};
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
        let (cx, cy) = (d.centroid_x.round() as i64, d.centroid_y.round() as i64);
        for t in -4..=4 {
            put(&mut out, cx + t, cy, CENTROID);
            put(&mut out, cx, cy + t, CENTROID);
        }
    }
    out
}

fn outline(img: &mut RgbImage, r: Rect, colour: Rgb<u8>) {
    let (x0, y0) = (r.x as i64, r.y as i64);
    let (x1, y1) = (x0 + r.width as i64 - 1, y0 + r.height as i64 - 1);
    for x in x0..=x1 {
        put(img, x, y0, colour);
        put(img, x, y1, colour);
    }
    for y in y0..=y1 {
        put(img, x0, y, colour);
        put(img, x1, y, colour);
    }
}

fn put(img: &mut RgbImage, x: i64, y: i64, colour: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, colour);
    }
}
