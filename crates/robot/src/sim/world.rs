//! The simulated world: a room with a bright tiled floor and textured walls,
//! the dark object (a disc, or a mask image standing on the floor), dark
//! distractor discs, and the robot: a differential drive whose wheels the
//! motor commands set. The robot's camera is a pinhole camera; its view is
//! rendered with lighting and sensor noise into 8-bit gray frames.
//!
//! Everything is allocated when the world is made; a step and a render
//! allocate nothing. The same scenario and seed give the same frames.

use std::f64::consts::PI;
use std::time::Duration;

use homing_capture::synthetic::Rng;
use homing_core::Command;
use homing_drive::wiring::{wheels, Wheel};

use crate::sim::scenario::Scenario;
use crate::target::Shape;

/// The robot's radius, metres: it cannot come closer than this to anything.
const ROBOT_RADIUS: f64 = 0.12;
/// Room margin around everything in the scenario, metres.
const ROOM_MARGIN: f64 = 3.0;
/// Normal deviates in the noise table.
const NORMALS: usize = 4096;
/// Most trail points kept (older ones are thinned out, never reallocated).
const TRAIL: usize = 2048;

/// A pose: position (metres) and heading (radians, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading, radians.
    pub heading: f64,
}

/// Something dark standing on the floor.
#[derive(Debug, Clone, Copy)]
struct Blob {
    x: f64,
    y: f64,
    /// Disc radius (or half the mask's width), metres.
    radius: f64,
    shade: u8,
    is_object: bool,
}

/// The robot's path, thinned as it grows, in fixed storage.
#[derive(Debug, Clone)]
pub struct Trail {
    points: Vec<(f32, f32)>,
    every: u64,
}

impl Trail {
    fn new() -> Self {
        Trail {
            points: Vec::with_capacity(TRAIL),
            every: 1,
        }
    }

    fn add(&mut self, frame: u64, p: &Pose) {
        if !frame.is_multiple_of(self.every) {
            return;
        }
        if self.points.len() == TRAIL {
            let kept: usize = (0..TRAIL).step_by(2).count();
            for i in 0..kept {
                self.points[i] = self.points[2 * i];
            }
            self.points.truncate(kept);
            self.every *= 2;
        }
        self.points.push((p.x as f32, p.y as f32));
    }

    /// The points, oldest first.
    pub fn points(&self) -> &[(f32, f32)] {
        &self.points
    }
}

/// The world of one scenario; see the module docs.
pub struct World {
    scenario: Scenario,
    mask: Option<Shape>,
    pose: Pose,
    object: (f64, f64),
    waypoint: usize,
    frame: u64,
    command: Command,
    rng: Rng,
    normals: Vec<f32>,
    room: (f64, f64, f64, f64),
    blobs: Vec<Blob>,
    columns: Vec<Column>,
    trail: Trail,
    /// The view before lighting and noise, and the poses it was drawn for.
    view: Vec<u8>,
    drawn: Option<(Pose, (f64, f64))>,
}

/// Per image column: the ray's direction and the wall it meets.
#[derive(Debug, Clone, Copy, Default)]
struct Column {
    dx: f64,
    dy: f64,
    wall_depth: f64,
    wall_u: f64,
}

impl World {
    /// The world at the scenario's start; `mask` is the object's shape when
    /// the scenario gives one.
    pub fn new(scenario: Scenario, mask: Option<Shape>) -> Self {
        let s = &scenario;
        let mut rng = Rng::new(s.seed);
        // Box-Muller, once: a table of standard normal deviates.
        let normals = (0..NORMALS)
            .map(|_| {
                let u1 = (rng.below(1 << 24) as f64 + 1.0) / (1u64 << 24) as f64;
                let u2 = rng.below(1 << 24) as f64 / (1u64 << 24) as f64;
                ((-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()) as f32
            })
            .collect();
        let mut xs = vec![s.robot.x, s.object.x];
        let mut ys = vec![s.robot.y, s.object.y];
        for p in &s.object.path {
            xs.push(p[0]);
            ys.push(p[1]);
        }
        for d in &s.distractor {
            xs.push(d.x);
            ys.push(d.y);
        }
        let fold = |v: &[f64], f: fn(f64, f64) -> f64| v.iter().copied().fold(v[0], f);
        let room = (
            fold(&xs, f64::min) - ROOM_MARGIN,
            fold(&ys, f64::min) - ROOM_MARGIN,
            fold(&xs, f64::max) + ROOM_MARGIN,
            fold(&ys, f64::max) + ROOM_MARGIN,
        );
        let mut blobs: Vec<Blob> = s
            .distractor
            .iter()
            .map(|d| Blob {
                x: d.x,
                y: d.y,
                radius: d.radius_m,
                shade: d.shade,
                is_object: false,
            })
            .collect();
        let object_radius = match (&mask, s.object.size_m) {
            (Some(m), Some(size)) => size * m.width as f64 / m.height.max(1) as f64 / 2.0,
            _ => s.object.radius_m,
        };
        blobs.push(Blob {
            x: s.object.x,
            y: s.object.y,
            radius: object_radius,
            shade: s.object.shade,
            is_object: true,
        });
        let pose = Pose {
            x: s.robot.x,
            y: s.robot.y,
            heading: s.robot.heading_deg.to_radians(),
        };
        let mut trail = Trail::new();
        trail.add(0, &pose);
        World {
            object: (s.object.x, s.object.y),
            columns: vec![Column::default(); s.camera.width],
            view: vec![0; s.camera.width * s.camera.height],
            drawn: None,
            scenario,
            mask,
            pose,
            waypoint: 0,
            frame: 0,
            command: Command::Stop,
            rng,
            normals,
            room,
            blobs,
            trail,
        }
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The robot's pose now.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The object's centre now, metres.
    pub fn object(&self) -> (f64, f64) {
        self.object
    }

    /// The object's radius on the floor, metres.
    pub fn object_radius(&self) -> f64 {
        self.blobs.last().map_or(0.0, |b| b.radius)
    }

    /// The distractors: (x, y, radius), metres.
    pub fn distractors(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.blobs
            .iter()
            .filter(|b| !b.is_object)
            .map(|b| (b.x, b.y, b.radius))
    }

    /// The room's extent: (x0, y0, x1, y1), metres.
    pub fn room(&self) -> (f64, f64, f64, f64) {
        self.room
    }

    /// The robot's path so far.
    pub fn trail(&self) -> &Trail {
        &self.trail
    }

    /// Frames rendered so far.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    /// Simulated time now.
    pub fn time(&self) -> Duration {
        Duration::from_secs_f64(self.frame as f64 / self.scenario.camera.fps)
    }

    /// The command the wheels follow.
    pub fn command(&self) -> Command {
        self.command
    }

    /// Sets the wheels (the simulated motors).
    pub fn drive(&mut self, command: Command) {
        self.command = command;
    }

    /// The gap between the robot and the object's edge, metres.
    pub fn distance(&self) -> f64 {
        let (dx, dy) = (self.object.0 - self.pose.x, self.object.1 - self.pose.y);
        (dx.hypot(dy) - self.object_radius()).max(0.0)
    }

    /// Where the object is seen from the robot, degrees left of straight ahead.
    pub fn bearing(&self) -> f64 {
        let (dx, dy) = (self.object.0 - self.pose.x, self.object.1 - self.pose.y);
        let a = dy.atan2(dx) - self.pose.heading;
        a.sin().atan2(a.cos()).to_degrees()
    }

    /// Advances one frame period: the wheels move the robot, the object
    /// moves along its path.
    pub fn step(&mut self) {
        let s = &self.scenario;
        let dt = 1.0 / s.camera.fps;
        let speed = |w: Wheel| match w {
            Wheel::Forward => 1.0,
            Wheel::Back => -1.0,
            Wheel::Stopped => 0.0,
        };
        let (l, r) = wheels(self.command);
        let (l, r) = (speed(l), speed(r));
        let v = (l + r) / 2.0 * s.robot.speed_mps;
        let w = (r - l) / 2.0 * s.robot.turn_dps.to_radians();
        let heading = self.pose.heading + w * dt / 2.0;
        let next = Pose {
            x: self.pose.x + v * dt * heading.cos(),
            y: self.pose.y + v * dt * heading.sin(),
            heading: self.pose.heading + w * dt,
        };
        let blocked = self.blobs.iter().any(|b| {
            let (bx, by) = if b.is_object { self.object } else { (b.x, b.y) };
            (next.x - bx).hypot(next.y - by) < b.radius + ROBOT_RADIUS
        });
        self.pose = if blocked {
            Pose {
                heading: next.heading,
                ..self.pose
            }
        } else {
            next
        };
        let path = &s.object.path;
        let mut travel = s.object.speed_mps * dt;
        while travel > 0.0 && self.waypoint < path.len() {
            let [tx, ty] = path[self.waypoint];
            let (dx, dy) = (tx - self.object.0, ty - self.object.1);
            let d = dx.hypot(dy);
            if d <= travel {
                self.object = (tx, ty);
                self.waypoint += 1;
                travel -= d;
            } else {
                self.object.0 += dx / d * travel;
                self.object.1 += dy / d * travel;
                travel = 0.0;
            }
        }
        if let Some(b) = self.blobs.last_mut() {
            (b.x, b.y) = self.object;
        }
        self.frame += 1;
        self.trail.add(self.frame, &self.pose);
    }

    /// The lighting gain at this frame.
    fn gain(&self) -> f64 {
        let l = &self.scenario.light;
        let t = (self.frame as f64 / self.scenario.frames.max(1) as f64).min(1.0);
        l.gain_start + (l.gain_end - l.gain_start) * t
    }

    /// Renders the camera's view into `out` (width × height bytes, packed).
    /// The view before lighting and noise is kept, and drawn again only when
    /// the robot or the object has moved (a robot standing still costs the
    /// noise alone).
    pub fn render(&mut self, out: &mut [u8]) {
        let c = self.scenario.camera;
        let (w, h) = (c.width, c.height);
        let out = &mut out[..w * h];
        let key = (self.pose, self.object);
        if self.drawn != Some(key) {
            let mut view = std::mem::take(&mut self.view);
            self.draw(&mut view);
            self.view = view;
            self.drawn = Some(key);
        }
        out.copy_from_slice(&self.view);
        self.expose(out);
    }

    /// Draws the view before lighting and noise into `out`.
    fn draw(&mut self, out: &mut [u8]) {
        let c = self.scenario.camera;
        let (w, h) = (c.width, c.height);
        let f = w as f64 / 2.0 / (c.fov_deg.to_radians() / 2.0).tan();
        let (cx, cy) = (w as f64 / 2.0, h as f64 / 2.0);
        let (sin, cos) = self.pose.heading.sin_cos();
        let (px, py) = (self.pose.x, self.pose.y);
        for (u, col) in self.columns.iter_mut().enumerate() {
            let lateral = (cx - (u as f64 + 0.5)) / f;
            // Forward (cos, sin) plus lateral × left (-sin, cos): depth 1 per unit.
            let (dx, dy) = (cos - lateral * sin, sin + lateral * cos);
            let (depth, along) = wall_hit(self.room, px, py, dx, dy);
            *col = Column {
                dx,
                dy,
                wall_depth: depth,
                wall_u: along,
            };
        }
        let hc = c.height_m;
        for v in 0..h {
            let row = &mut out[v * w..(v + 1) * w];
            let below = v as f64 + 0.5 - cy;
            let floor_depth = if below > 0.0 {
                f * hc / below
            } else {
                f64::INFINITY
            };
            for (p, col) in row.iter_mut().zip(&self.columns) {
                *p = if floor_depth < col.wall_depth {
                    floor_texture(px + floor_depth * col.dx, py + floor_depth * col.dy)
                } else {
                    let z = hc - below * col.wall_depth / f;
                    wall_texture(col.wall_u, z)
                };
            }
        }
        self.draw_blobs(out, f);
    }

    /// Draws the object and distractors, farthest first.
    fn draw_blobs(&mut self, out: &mut [u8], f: f64) {
        let c = self.scenario.camera;
        let (w, h) = (c.width, c.height);
        let (cx, cy) = (w as f64 / 2.0, h as f64 / 2.0);
        let (sin, cos) = self.pose.heading.sin_cos();
        let (px, py) = (self.pose.x, self.pose.y);
        // Depth order, in place and without allocating.
        let depth = |b: &Blob| (b.x - px) * cos + (b.y - py) * sin;
        self.blobs.sort_unstable_by(|a, b| {
            depth(b)
                .total_cmp(&depth(a))
                .then(a.is_object.cmp(&b.is_object))
        });
        for b in &self.blobs {
            let d = depth(b);
            if d < 0.05 {
                continue;
            }
            let lateral = -(b.x - px) * sin + (b.y - py) * cos;
            let sx = cx - f * lateral / d;
            match (&self.mask, b.is_object, self.scenario.object.size_m) {
                (Some(mask), true, Some(size)) => {
                    let height = f * size / d;
                    let sy = cy + f * (c.height_m - size / 2.0) / d;
                    draw_mask(
                        out,
                        w,
                        h,
                        mask,
                        (sx, sy),
                        height,
                        self.scenario.object.tilt_deg,
                        b.shade,
                    );
                }
                _ => {
                    let r = f * b.radius / d;
                    let sy = cy + f * (c.height_m - b.radius) / d;
                    draw_disc(out, w, h, (sx, sy), r, b.shade);
                }
            }
        }
        // The object last in the list again, where `step` finds it.
        let object = self.blobs.iter().position(|b| b.is_object).unwrap_or(0);
        let last = self.blobs.len() - 1;
        self.blobs.swap(object, last);
    }

    /// Lighting gain, Gaussian noise, salt and pepper.
    fn expose(&mut self, out: &mut [u8]) {
        let gain = self.gain() as f32;
        let sigma = self.scenario.noise.gaussian_sigma as f32;
        let salt = (self.scenario.noise.salt_pepper * (1u64 << 32) as f64) as u64;
        for p in out.iter_mut() {
            let bits = self.rng.next_u64();
            let n = self.normals[(bits >> 52) as usize & (NORMALS - 1)];
            let v = *p as f32 * gain + n * sigma;
            *p = if (bits & 0xFFFF_FFFF) < salt {
                if bits & (1 << 40) == 0 {
                    0
                } else {
                    255
                }
            } else {
                v.clamp(0.0, 255.0) as u8
            };
        }
    }
}

/// Where the ray from (`px`, `py`) along (`dx`, `dy`) meets the room's
/// walls: its depth (units of the ray) and the position along that wall.
fn wall_hit(room: (f64, f64, f64, f64), px: f64, py: f64, dx: f64, dy: f64) -> (f64, f64) {
    let (x0, y0, x1, y1) = room;
    let tx = if dx > 0.0 {
        (x1 - px) / dx
    } else if dx < 0.0 {
        (x0 - px) / dx
    } else {
        f64::INFINITY
    };
    let ty = if dy > 0.0 {
        (y1 - py) / dy
    } else if dy < 0.0 {
        (y0 - py) / dy
    } else {
        f64::INFINITY
    };
    if tx < ty {
        (tx.max(0.01), py + tx * dy)
    } else {
        (ty.max(0.01), px + ty * dx)
    }
}

/// ⌊v⌋ for the textures, without the libm call.
#[inline(always)]
fn floor(v: f64) -> i64 {
    let t = v as i64;
    t - i64::from(v < t as f64)
}

/// A cheap integer hash of a cell, for texture grain.
fn hash(a: i64, b: i64) -> u32 {
    let mut h = (a as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (b as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    h ^= h >> 29;
    (h.wrapping_mul(0x1656_67B1_9E37_79F9) >> 40) as u32
}

/// The floor at (x, y): 0.5 m tiles in two light shades, with grain.
fn floor_texture(x: f64, y: f64) -> u8 {
    let (tx, ty) = (floor(x * 2.0), floor(y * 2.0));
    let tile = if (tx + ty) & 1 == 0 { 172 } else { 200 };
    let grain = hash(floor(x * 25.0), floor(y * 25.0)) % 18;
    tile + grain as u8
}

/// The wall at position `u` along it and height `z`: light panels with seams and grain.
fn wall_texture(u: f64, z: f64) -> u8 {
    let panel = floor(u / 0.8);
    let seam = u / 0.8 - (panel as f64) < 0.02;
    let base = if seam {
        180
    } else if panel & 1 == 0 {
        214
    } else {
        196
    };
    let band = if floor(z / 0.6) & 1 == 0 { 0 } else { 8 };
    let grain = hash(floor(u * 20.0), floor(z * 20.0)) % 12;
    (base + band + grain as i32).min(255) as u8
}

/// Fills the disc of radius `r` pixels around `centre`.
fn draw_disc(out: &mut [u8], w: usize, h: usize, centre: (f64, f64), r: f64, shade: u8) {
    let (x0, x1) = (
        (centre.0 - r).floor().max(0.0),
        (centre.0 + r).ceil().min(w as f64),
    );
    let (y0, y1) = (
        (centre.1 - r).floor().max(0.0),
        (centre.1 + r).ceil().min(h as f64),
    );
    for y in y0 as usize..y1.max(y0) as usize {
        let dy = y as f64 + 0.5 - centre.1;
        for x in x0 as usize..x1.max(x0) as usize {
            let dx = x as f64 + 0.5 - centre.0;
            if dx * dx + dy * dy <= r * r {
                out[y * w + x] = shade;
            }
        }
    }
}

/// Fills `mask` scaled to `height` pixels and turned `tilt` degrees
/// counter-clockwise, centred at `centre`.
#[allow(clippy::too_many_arguments)]
fn draw_mask(
    out: &mut [u8],
    w: usize,
    h: usize,
    mask: &Shape,
    centre: (f64, f64),
    height: f64,
    tilt: f64,
    shade: u8,
) {
    let scale = height / mask.height.max(1) as f64;
    let (mw, mh) = (mask.width as f64 * scale, mask.height as f64 * scale);
    let reach = mw.hypot(mh) / 2.0 + 1.0;
    let (s, c) = tilt.to_radians().sin_cos();
    let x0 = (centre.0 - reach).floor().max(0.0) as usize;
    let x1 = ((centre.0 + reach).ceil().max(0.0) as usize).min(w);
    let y0 = (centre.1 - reach).floor().max(0.0) as usize;
    let y1 = ((centre.1 + reach).ceil().max(0.0) as usize).min(h);
    for y in y0..y1 {
        for x in x0..x1 {
            let (dx, dy) = (x as f64 + 0.5 - centre.0, y as f64 + 0.5 - centre.1);
            // As `target::rotated`: undo the on-screen counter-clockwise turn, then unscale.
            let u = (c * dx - s * dy) / scale + mask.width as f64 / 2.0;
            let v = (s * dx + c * dy) / scale + mask.height as f64 / 2.0;
            if u >= 0.0 && v >= 0.0 {
                let (u, v) = (u as usize, v as usize);
                if u < mask.width && v < mask.height && mask.pixels[v * mask.width + u] >= 128 {
                    out[y * w + x] = shade;
                }
            }
        }
    }
}
