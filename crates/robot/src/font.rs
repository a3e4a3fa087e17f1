//! A 3×5 pixel font for the live view's status line: upper-case letters,
//! digits and a little punctuation; anything else is a blank.

use image::{Rgb, RgbImage};

/// Glyphs as 5 rows of 3 pixels, `#` lit, top row first.
const GLYPHS: [(char, &str); 40] = [
    ('A', ".#.#.#####.##.#"),
    ('B', "##.#.###.#.###."),
    ('C', ".###..#..#...##"),
    ('D', "##.#.##.##.###."),
    ('E', "####..##.#..###"),
    ('F', "####..##.#..#.."),
    ('G', ".###..#.##.#.##"),
    ('H', "#.##.#####.##.#"),
    ('I', "###.#..#..#.###"),
    ('J', "..#..#..##.#.#."),
    ('K', "#.##.###.#.##.#"),
    ('L', "#..#..#..#..###"),
    ('M', "#.########.##.#"),
    ('N', "##.#.##.##.##.#"),
    ('O', ".#.#.##.##.#.#."),
    ('P', "##.#.###.#..#.."),
    ('Q', ".#.#.##.###..##"),
    ('R', "##.#.###.#.##.#"),
    ('S', ".###...#...###."),
    ('T', "###.#..#..#..#."),
    ('U', "#.##.##.##.####"),
    ('V', "#.##.##.##.#.#."),
    ('W', "#.##.########.#"),
    ('X', "#.##.#.#.#.##.#"),
    ('Y', "#.##.#.#..#..#."),
    ('Z', "###..#.#.#..###"),
    ('0', "####.##.##.####"),
    ('1', ".#.##..#..#.###"),
    ('2', "##...#.#.#..###"),
    ('3', "##...#.#...###."),
    ('4', "#.##.####..#..#"),
    ('5', "####..##...###."),
    ('6', ".###..####.####"),
    ('7', "###..#.#..#..#."),
    ('8', "####.#####.####"),
    ('9', "####.####..###."),
    ('.', ".............#."),
    (':', "....#.....#...."),
    ('-', "......###......"),
    ('/', "..#..#.#.#..#.."),
];

/// Pixels a character advances at scale 1 (3 lit, 1 gap).
pub const ADVANCE: u32 = 4;
/// Rows of a line at scale 1 (5 lit, 2 gap).
pub const LINE: u32 = 7;

/// The 15 pixels of `c` (upper-cased), row-major; a blank if it has no glyph.
fn glyph(c: char) -> [bool; 15] {
    let c = c.to_ascii_uppercase();
    let rows = GLYPHS
        .iter()
        .find(|(g, _)| *g == c)
        .map_or("", |(_, rows)| rows);
    let mut lit = [false; 15];
    for (p, b) in lit.iter_mut().zip(rows.bytes()) {
        *p = b == b'#';
    }
    lit
}

/// Draws `text` with its top-left corner at (`x`, `y`), each font pixel
/// `scale` × `scale` image pixels; what falls outside the image is clipped.
pub fn text(img: &mut RgbImage, x: u32, y: u32, scale: u32, text: &str, colour: Rgb<u8>) {
    for (i, c) in text.chars().enumerate() {
        let left = x + i as u32 * ADVANCE * scale;
        for (p, _) in glyph(c).iter().enumerate().filter(|(_, &on)| on) {
            let (gx, gy) = (left + (p as u32 % 3) * scale, y + (p as u32 / 3) * scale);
            for (dx, dy) in (0..scale).flat_map(|dx| (0..scale).map(move |dy| (dx, dy))) {
                if gx + dx < img.width() && gy + dy < img.height() {
                    img.put_pixel(gx + dx, gy + dy, colour);
                }
            }
        }
    }
}
