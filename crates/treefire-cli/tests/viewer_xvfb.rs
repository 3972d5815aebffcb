//! `treefire view --frames 60 --screenshot` in a real window on a virtual X
//! display (Xvfb, started here), drawn by whatever wgpu adapter exists
//! (Mesa's lavapipe in CI). The screenshot must show the tree and its fire in
//! the view and the panel beside it. Without Xvfb or an adapter the test
//! prints "skipped: …" and passes.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Kills the Xvfb server when the test ends, however it ends.
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts `Xvfb :N` on a free display number; `None` if Xvfb is missing or does not come up.
fn start_xvfb() -> Option<(Server, String)> {
    for n in (100 + std::process::id() % 400..).take(20) {
        if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() || Path::new(&format!("/tmp/.X{n}-lock")).exists() {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([format!(":{n}").as_str(), "-screen", "0", "1400x900x24", "-nolisten", "tcp"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .ok()?;
        let mut server = Server(child);
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(10) {
            if socket.exists() {
                return Some((server, format!(":{n}")));
            }
            if let Ok(Some(_)) = server.0.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    None
}

/// RGBA8 pixels of a PNG, with its size.
fn read_png(path: &Path) -> (Vec<u8>, usize, usize) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba, "screenshot is RGBA");
    buf.truncate(info.buffer_size());
    (buf, info.width as usize, info.height as usize)
}

fn fire_coloured(p: &[u8]) -> bool {
    let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
    r > 180 && g > 40 && g < r - 30 && b < g
}

fn bark_coloured(p: &[u8]) -> bool {
    let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
    r > 50 && r < 160 && g > 30 && g < r && b < g && r - b > 30
}

#[test]
fn viewer_window_shows_tree_fire_and_panel() {
    let Some((_server, display)) = start_xvfb() else {
        println!("skipped: Xvfb is not installed or did not start (apt-get install xvfb)");
        return;
    };
    // Kept after the test so that a person can look at it.
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer_xvfb.png");
    let _ = std::fs::remove_file(&shot);
    let mut child = Command::new(env!("CARGO_BIN_EXE_treefire"))
        .args(["view", "--frames", "60", "--screenshot"])
        .arg(&shot)
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        // Without it Mesa and winit complained on stderr; the viewer now sets a private one.
        .env_remove("XDG_RUNTIME_DIR")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed() > Duration::from_secs(600) {
            let _ = child.kill();
            panic!("treefire view did not finish 60 frames in 10 min");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("adapter") {
        println!("skipped: no GPU adapter ({})", stderr.trim());
        return;
    }
    assert!(out.status.success(), "treefire view failed: {stderr}");
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "noise on stderr: {stderr}");
    let (px, w, h) = read_png(&shot);
    assert!(w >= 800 && h >= 500, "screenshot {w}×{h}");
    let at = |x: usize, y: usize| &px[4 * (y * w + x)..4 * (y * w + x) + 4];

    // The panel is the right 320 logical pixels; the view is the rest.
    let scale = w as f32 / 1280.0;
    let split = w - (330.0 * scale) as usize;
    let (mut fire, mut bark, mut view_sum, mut panel_sum) = (0usize, 0usize, [0f64; 3], [0f64; 3]);
    let (mut lum_sum, mut lum_sq) = (0f64, 0f64);
    for y in 0..h {
        for x in 0..w {
            let p = at(x, y);
            let target = if x < split { &mut view_sum } else { &mut panel_sum };
            for c in 0..3 {
                target[c] += p[c] as f64;
            }
            let l = (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0;
            lum_sum += l;
            lum_sq += l * l;
            if x < split {
                fire += fire_coloured(p) as usize;
                bark += bark_coloured(p) as usize;
            }
        }
    }
    let n = (w * h) as f64;
    let sd = (lum_sq / n - (lum_sum / n).powi(2)).max(0.0).sqrt();
    println!("screenshot {w}×{h}: {fire} fire pixels, {bark} bark pixels, luminance sd {sd:.1}");
    assert!(sd > 10.0, "the screenshot is nearly uniform (sd {sd:.1})");
    assert!(fire > 200, "only {fire} fire-coloured pixels in the view");
    assert!(bark > 200, "only {bark} bark-coloured pixels in the view (no tree?)");
    let nv = (split * h) as f64;
    let np = ((w - split) * h) as f64;
    let diff: f64 = (0..3).map(|c| (view_sum[c] / nv - panel_sum[c] / np).abs()).sum();
    assert!(diff > 6.0, "panel and view look alike (mean colour difference {diff:.1})");
}

/// A render scale outside 0.1–1 is refused in one line before any window opens (no display needed).
#[test]
fn a_bad_render_scale_is_one_line_and_no_window() {
    for bad in ["0", "1.5", "NaN", "-0.5"] {
        let out = Command::new(env!("CARGO_BIN_EXE_treefire"))
            .args(["view", "--frames", "1", &format!("--render-scale={bad}")])
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "--render-scale {bad} was accepted");
        assert!(stderr.contains("--render-scale") && stderr.contains("0.1 and 1"), "{bad}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{bad}: not one line: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// A screenshot that cannot be written: one line, its cause said once.
#[test]
fn an_unwritable_screenshot_is_one_line_with_its_cause_once() {
    let Some((_server, display)) = start_xvfb() else {
        println!("skipped: Xvfb is not installed or did not start (apt-get install xvfb)");
        return;
    };
    let out = Command::new(env!("CARGO_BIN_EXE_treefire"))
        .args(["view", "--frames", "3", "--screenshot", "/proc/a.png", "--render-scale", "0.2"])
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if stderr.contains("adapter") {
        println!("skipped: no GPU adapter ({})", stderr.trim());
        return;
    }
    assert!(!out.status.success());
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    let line = errors[0];
    assert!(line.contains("/proc/a.png"), "{line}");
    // Each cause once: no clause repeats.
    let parts: Vec<&str> = line.split(": ").collect();
    for (i, p) in parts.iter().enumerate() {
        assert!(!parts[i + 1..].contains(p) || p.len() < 4, "repeated `{p}` in {line}");
    }
}

/// A DISPLAY with no server behind it: one line, no winit or registry paths.
#[test]
fn a_display_without_a_server_is_one_clear_line() {
    let out = Command::new(env!("CARGO_BIN_EXE_treefire"))
        .args(["view", "--frames", "1"])
        .env("DISPLAY", ":77")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(!stderr.contains(".cargo") && !stderr.contains("EventLoopError"), "{stderr}");
    assert!(stderr.contains(":77") || stderr.contains("adapter"), "{stderr}");
}
