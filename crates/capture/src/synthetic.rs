//! A deterministic synthetic scene: a dark disc on a bright, noisy background.
//!
//! The same seed always renders the same pixels, so benchmarks, tests and the
//! simulator see reproducible frames. Rendering writes into a caller frame and
//! allocates nothing.

use homing_core::FrameMut;

/// A small, fast, deterministic pseudo-random generator (xorshift64*).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed` (0 is replaced by 1).
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// A value in `0..n` (`n` > 0).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n.max(1)
    }
}

/// What the synthetic camera sees.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Disc centre column, in pixels.
    pub object_x: f32,
    /// Disc centre row, in pixels.
    pub object_y: f32,
    /// Disc radius in pixels; 0 renders no object.
    pub radius: f32,
    /// Percentage of pixels replaced by salt (255) or pepper (0) noise.
    pub noise_percent: u8,
    /// Number of 3×3 dark distractor blobs.
    pub distractors: u8,
    /// Seed of the noise; the same seed renders the same frame.
    pub seed: u64,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            object_x: 400.0,
            object_y: 260.0,
            radius: 30.0,
            noise_percent: 15,
            distractors: 12,
            seed: 1,
        }
    }
}

/// Background gray levels (before noise) and the object's.
const BACKGROUND: (u8, u8) = (190, 40);
const OBJECT: (u8, u8) = (25, 30);

impl Scene {
    /// Renders the scene into `frame`: background 190..230, object and
    /// distractors 25..55, then salt-and-pepper noise. Cost: a few ops per pixel.
    pub fn render(&self, frame: &mut FrameMut<'_>) {
        let (w, h) = (frame.width() as u64, frame.height() as u64);
        let mut rng = Rng::new(self.seed);
        let mut blobs = [(0i64, 0i64); 256];
        for b in blobs.iter_mut().take(self.distractors as usize) {
            *b = (rng.below(w) as i64, rng.below(h) as i64);
        }
        let blobs = &blobs[..self.distractors as usize];
        let r2 = self.radius * self.radius;
        for y in 0..frame.height() {
            let dy = y as f32 - self.object_y;
            let row = frame.row_mut(y);
            for (x, px) in row.iter_mut().enumerate() {
                let dx = x as f32 - self.object_x;
                let dark = (self.radius > 0.0 && dx * dx + dy * dy <= r2)
                    || blobs
                        .iter()
                        .any(|&(bx, by)| (x as i64 - bx).abs() <= 1 && (y as i64 - by).abs() <= 1);
                let (base, spread) = if dark { OBJECT } else { BACKGROUND };
                let roll = rng.below(200);
                *px = if roll < self.noise_percent as u64 {
                    0
                } else if roll < 2 * self.noise_percent as u64 {
                    255
                } else {
                    base + rng.below(spread as u64) as u8
                };
            }
        }
    }
}
