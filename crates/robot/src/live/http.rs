//! The HTTP side: a thread per connection, each request bounded in size
//! and time, one response per connection (`Connection: close`).

use std::fmt::Write as _;
use std::io::{self, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use super::shared::{lock, Shared};

/// The page, embedded in the binary.
const PAGE: &str = include_str!("page.html");
/// The longest request head accepted (request line and headers), bytes.
pub const MAX_HEAD: usize = 8192;
/// The time a client has to send its whole request head.
pub const HEAD_TIMEOUT: Duration = Duration::from_secs(5);
/// A viewer that takes no bytes for this long is dropped.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(10);
/// Connections beyond the stream viewers (page, figures, stills) at once.
const OTHER_CONNECTIONS: usize = 16;
/// The stream's part boundary.
const BOUNDARY: &str = "homing-frame";

/// Accepts connections for ever, each on its own thread.
pub(super) fn serve(listener: TcpListener, shared: Arc<Shared>) {
    let limit = shared.max_viewers + OTHER_CONNECTIONS;
    for conn in listener.incoming() {
        let Ok(mut stream) = conn else {
            // Out of descriptors, most likely: let some connections end.
            thread::sleep(Duration::from_millis(50));
            continue;
        };
        if shared.connections.fetch_add(1, Ordering::AcqRel) >= limit {
            shared.connections.fetch_sub(1, Ordering::AcqRel);
            let _ = stream.set_write_timeout(Some(Duration::from_millis(200)));
            let _ = respond(&mut stream, 503, "text/plain", b"too many connections\n");
            continue;
        }
        let counted = Counted(shared.clone());
        let _ = thread::Builder::new()
            .name("homing-viewer".into())
            .spawn(move || {
                let _ = handle(stream, &counted.0);
                drop(counted);
            });
    }
}

/// One connection counted while it lives (also when its thread never ran).
struct Counted(Arc<Shared>);

impl Drop for Counted {
    fn drop(&mut self) {
        self.0.connections.fetch_sub(1, Ordering::AcqRel);
    }
}

/// Why a request head was not read.
#[derive(Debug, PartialEq, Eq)]
enum Refused {
    /// Longer than [`MAX_HEAD`].
    TooLarge,
    /// Not `METHOD TARGET HTTP/x`.
    Malformed,
}

/// Reads one request head within [`HEAD_TIMEOUT`] and [`MAX_HEAD`]; gives
/// the method and target of its request line.
fn read_head(stream: &mut TcpStream) -> io::Result<Result<(String, String), Refused>> {
    let deadline = Instant::now() + HEAD_TIMEOUT;
    let mut buf = [0u8; MAX_HEAD];
    let mut len = 0;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(io::ErrorKind::TimedOut.into());
        }
        stream.set_read_timeout(Some(left))?;
        let n = stream.read(&mut buf[len..])?;
        if n == 0 {
            return Err(io::ErrorKind::UnexpectedEof.into());
        }
        len += n;
        let head = &buf[..len];
        if head.windows(4).any(|w| w == b"\r\n\r\n") || head.windows(2).any(|w| w == b"\n\n") {
            return Ok(request_line(head));
        }
        if len == MAX_HEAD {
            return Ok(Err(Refused::TooLarge));
        }
    }
}

/// The method and target of `head`'s first line.
fn request_line(head: &[u8]) -> Result<(String, String), Refused> {
    let line = head.split(|&b| b == b'\n').next().unwrap_or_default();
    let line = std::str::from_utf8(line).map_err(|_| Refused::Malformed)?;
    let mut words = line.trim_end_matches('\r').split(' ');
    match (words.next(), words.next(), words.next(), words.next()) {
        (Some(method), Some(target), Some(version), None)
            if version.starts_with("HTTP/") && target.starts_with('/') =>
        {
            Ok((method.to_string(), target.to_string()))
        }
        _ => Err(Refused::Malformed),
    }
}

/// Serves one connection.
fn handle(mut stream: TcpStream, shared: &Shared) -> io::Result<()> {
    stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
    let (method, target) = match read_head(&mut stream)? {
        Ok(request) => request,
        Err(Refused::TooLarge) => {
            let body = format!("request head longer than {MAX_HEAD} bytes\n");
            return respond(&mut stream, 431, "text/plain", body.as_bytes());
        }
        Err(Refused::Malformed) => {
            return respond(&mut stream, 400, "text/plain", b"not an HTTP request\n");
        }
    };
    if method != "GET" {
        return respond(&mut stream, 405, "text/plain", b"only GET is served\n");
    }
    let path = target.split('?').next().unwrap_or_default();
    match path {
        "/" | "/index.html" => respond(
            &mut stream,
            200,
            "text/html; charset=utf-8",
            PAGE.as_bytes(),
        ),
        "/stream.mjpeg" => stream_mjpeg(&mut stream, shared),
        "/frame.jpg" => match shared.next_jpeg(current(shared), Duration::from_secs(2)) {
            Some((_, jpeg)) => respond(&mut stream, 200, "image/jpeg", &jpeg),
            None => respond(&mut stream, 503, "text/plain", b"no frame yet\n"),
        },
        "/telemetry" => {
            let stats = *lock(&shared.stats);
            let json = telemetry(
                &stats,
                shared.viewers.load(Ordering::Acquire),
                current(shared),
            );
            respond(&mut stream, 200, "application/json", json.as_bytes())
        }
        "/map.png" => {
            let map = lock(&shared.map).clone();
            match map {
                Some(draw) => respond(&mut stream, 200, "image/png", &draw()),
                None => respond(
                    &mut stream,
                    404,
                    "text/plain",
                    b"no map: only homing sim draws one\n",
                ),
            }
        }
        _ => {
            let body = format!("no such page: {path} (the view is at /)\n");
            respond(&mut stream, 404, "text/plain", body.as_bytes())
        }
    }
}

/// The sequence number of the latest JPEG.
fn current(shared: &Shared) -> u64 {
    lock(&shared.latest).seq
}

/// One viewer's stream, until it goes away or stops reading.
fn stream_mjpeg(stream: &mut TcpStream, shared: &Shared) -> io::Result<()> {
    let _viewer = Viewer::join(shared);
    if shared.viewers.load(Ordering::Acquire) > shared.max_viewers {
        let body = format!(
            "at most {} viewers at once: close another view and reload\n",
            shared.max_viewers
        );
        return respond(stream, 503, "text/plain", body.as_bytes());
    }
    write!(
        stream,
        "HTTP/1.1 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary={BOUNDARY}\r\n\
         Cache-Control: no-store\r\nConnection: close\r\n\r\n"
    )?;
    let mut seen = 0;
    loop {
        // With no new frame for a second (the run is over, or the camera is
        // away) the last one goes again: that is how a viewer who left is
        // noticed.
        let Some((seq, jpeg)) = shared.next_jpeg(seen, Duration::from_secs(1)) else {
            continue;
        };
        seen = seq;
        write!(
            stream,
            "--{BOUNDARY}\r\nContent-Type: image/jpeg\r\nContent-Length: {}\r\n\r\n",
            jpeg.len()
        )?;
        stream.write_all(&jpeg)?;
        stream.write_all(b"\r\n")?;
    }
}

/// A stream viewer, counted while it lives.
struct Viewer<'a>(&'a Shared);

impl<'a> Viewer<'a> {
    fn join(shared: &'a Shared) -> Self {
        shared.viewers.fetch_add(1, Ordering::AcqRel);
        Viewer(shared)
    }
}

impl Drop for Viewer<'_> {
    fn drop(&mut self) {
        self.0.viewers.fetch_sub(1, Ordering::AcqRel);
    }
}

/// The figures as one JSON object, with the viewers now and the frames
/// encoded so far.
fn telemetry(s: &super::Stats, viewers: usize, encoded: u64) -> String {
    let mut json = String::with_capacity(320);
    let _ = write!(
        json,
        "{{\"frames\":{},\"fps\":{:.1},\"process_us\":{:.0},\"k\":{},\"command\":\"{}\",\
         \"status\":\"{}\",\"found\":{},\"confirmed\":{},\"dropped\":{},\"skipped\":{},\
         \"faults\":{},\"reached\":{},\"ended\":{},\"viewers\":{},\"encoded\":{}}}",
        s.frames,
        s.fps,
        s.process_us,
        s.median,
        s.command.name(),
        s.status,
        s.found,
        s.status == "confirmed",
        s.dropped,
        s.skipped,
        s.faults,
        s.reached,
        s.ended,
        viewers,
        encoded
    );
    json
}

/// A whole response with `body`.
fn respond(stream: &mut TcpStream, code: u16, kind: &str, body: &[u8]) -> io::Result<()> {
    let reason = match code {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        405 => "Method Not Allowed",
        431 => "Request Header Fields Too Large",
        _ => "Service Unavailable",
    };
    write!(
        stream,
        "HTTP/1.1 {code} {reason}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    stream.write_all(body)?;
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::{request_line, Refused};

    #[test]
    fn request_lines() {
        assert_eq!(
            request_line(b"GET /telemetry?t=1 HTTP/1.1\r\nHost: x\r\n\r\n"),
            Ok(("GET".into(), "/telemetry?t=1".into()))
        );
        assert_eq!(request_line(b"GET /\n\n"), Err(Refused::Malformed));
        assert_eq!(
            request_line(b"GET x HTTP/1.1\r\n\r\n"),
            Err(Refused::Malformed)
        );
        assert_eq!(
            request_line(b"\xff\xfe / HTTP/1.1\r\n\r\n"),
            Err(Refused::Malformed)
        );
        assert_eq!(
            request_line(b"GET / HTTP/1.1 x\r\n\r\n"),
            Err(Refused::Malformed)
        );
    }
}
