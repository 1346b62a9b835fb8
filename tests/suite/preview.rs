//! The preview library end to end: renders and plots are written as PNG, read back by the `png` crate and
//! by an independent standard-library Python reader, and checked for content, geometry and determinism.

use crate::common;

use glam::{Vec3, Vec3A};
use hysph::io::stats;
use hysph::preview::colormap::luma;
use hysph::preview::contact_sheet::{write_contact_sheet, SheetLayout};
use hysph::preview::render::{colour_bar_layout, project};
use hysph::preview::{plots, render, Camera, Colormap, RenderSettings, RgbImage, Splats};
use rand::{Rng, SeedableRng};
use std::path::Path;

const TANK_MIN: Vec3 = Vec3::new(-2.0, 0.0, -0.75);
const TANK_MAX: Vec3 = Vec3::new(2.0, 3.0, 0.75);
const RADIUS: f32 = 0.025;

/// A collapsing-column-like particle set in the 59K dam break's tank: a lattice of spacing 2r under a
/// surface falling from 1 m at the left wall, with a speed growing towards the front of the wave.
fn water() -> (Vec<Vec3A>, Vec<f32>) {
    let (mut x, mut speed) = (Vec::new(), Vec::new());
    let d = 2.0 * RADIUS;
    for i in 0..60 {
        for j in 0..25 {
            for k in 0..28 {
                let p = Vec3A::new(
                    -1.95 + i as f32 * d,
                    0.05 + j as f32 * d,
                    -0.7 + k as f32 * d,
                );
                let surface = 1.0 - 0.9 * (p.x + 1.95) / 3.0;
                if p.y < surface {
                    x.push(p);
                    speed.push(((p.x + 1.95) * 1.2 + 0.3 * p.y).min(4.0));
                }
            }
        }
    }
    (x, speed)
}

fn settings(w: u32, h: u32) -> RenderSettings {
    let mut s = RenderSettings::new(w, h, RADIUS);
    s.range = (0.0, 4.0);
    s
}

fn camera() -> Camera {
    Camera::framing(TANK_MIN, TANK_MAX)
}

/// Runs the standard-library Python PNG reader; returns its JSON and the raw RGB rows it decoded.
/// Decodes with the png crate directly; returns (width, height, colour type, RGB bytes).
fn decode_with_png_crate(path: &Path) -> (u32, u32, png::ColorType, Vec<u8>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, info.color_type, buf)
}

/// Copies `path` into `$HYSPH_PREVIEW_KEEP/` when that is set, to look at the test images.
fn keep(path: &Path) {
    if let Ok(dir) = std::env::var("HYSPH_PREVIEW_KEEP") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(path, Path::new(&dir).join(path.file_name().unwrap())).unwrap();
    }
}

fn grey_variance(img: &RgbImage) -> f64 {
    let g: Vec<f64> = img
        .data
        .chunks(3)
        .map(|p| luma([p[0], p[1], p[2]]) as f64)
        .collect();
    let mean = g.iter().sum::<f64>() / g.len() as f64;
    g.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / g.len() as f64
}

#[test]
fn render_writes_a_png_both_decoders_read_with_water_and_a_colour_bar() {
    let dir = tempfile::tempdir().unwrap();
    let (x, speed) = water();
    assert!(x.len() > 10_000, "{} particles", x.len());
    let s = settings(480, 270);
    let img = render(&Splats::new(&x, &speed), &camera(), &s).unwrap();
    let path = dir.path().join("frame_0001.png");
    img.write_png(&path).unwrap();
    keep(&path);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "no temporary file left: {names:?}");

    let (w, h, colour, bytes) = decode_with_png_crate(&path);
    assert_eq!((w, h, colour), (480, 270, png::ColorType::Rgb));
    assert_eq!(bytes, img.data);

    let (info, raw) = common::read_png_outside(&path);
    assert_eq!(info["width"], 480);
    assert_eq!(info["height"], 270);
    assert_eq!(info["colour_type"], 2);
    assert_eq!(
        raw, img.data,
        "Python's decoding matches the rendered pixels"
    );
    assert!(info["grey_variance"].as_f64().unwrap() > 100.0, "{info}");
    assert!(grey_variance(&img) > 100.0);

    // Water covers a good part of the image and is not the background colour.
    let water_px = img.data.chunks(3).filter(|p| *p != s.background).count();
    let total = (w * h) as usize;
    assert!(
        water_px > total / 10 && water_px < total * 9 / 10,
        "{water_px} of {total}"
    );
    // Slow water (left) is darker than fast water (right) in the ocean map: compare two lit pixels on the
    // front face, projected from particle positions.
    let px = |p: Vec3| {
        let (sx, sy, _) = project(&camera(), w, h, p).unwrap();
        img.get(sx as u32, sy as u32)
    };
    let slow = px(Vec3::new(-1.8, 0.5, 0.7));
    let fast = px(Vec3::new(0.8, 0.1, 0.7));
    assert!(
        luma(fast) > luma(slow) + 40.0,
        "slow {slow:?} fast {fast:?}"
    );

    // The colour bar: its centre column brightens monotonically from the bottom (min) to the top (max)
    // (up to 8-bit rounding) and ends at the colour map's ends; tick labels are drawn to its right.
    let (bar, _) = colour_bar_layout(w, h).expect("room for a colour bar");
    let cx = (bar.x0 + bar.x1) / 2;
    let column: Vec<f32> = (bar.y0..bar.y1)
        .rev()
        .map(|y| luma(img.get(cx, y)))
        .collect();
    for pair in column.windows(2) {
        assert!(
            pair[1] >= pair[0] - 0.6,
            "bar column not monotonic: {pair:?}"
        );
    }
    assert!(column.last().unwrap() - column[0] > 150.0);
    assert_eq!(img.get(cx, bar.y1 - 1), Colormap::Ocean.sample(0.0));
    assert_eq!(img.get(cx, bar.y0), Colormap::Ocean.sample(1.0));
    let ink = [225, 228, 235];
    let label_px = (bar.y0..bar.y1)
        .flat_map(|y| (bar.x1 + 2..w).map(move |x| (x, y)))
        .filter(|&(x, y)| img.get(x, y) == ink)
        .count();
    assert!(label_px > 50, "{label_px} label pixels");
    // Without the bar those pixels are background.
    let mut no_bar = s.clone();
    no_bar.colour_bar = false;
    let plain = render(&Splats::new(&x, &speed), &camera(), &no_bar).unwrap();
    assert_eq!(plain.get(cx, (bar.y0 + bar.y1) / 2), s.background);
}

#[test]
fn a_particle_at_the_camera_target_lands_at_the_image_centre() {
    let cameras = [
        camera(),
        Camera {
            position: Vec3::new(3.0, 2.5, -4.0),
            target: Vec3::new(0.3, 0.4, 0.1),
            up: Vec3::new(0.1, 1.0, 0.0),
            fov: 30.0,
        },
    ];
    for cam in cameras {
        for (w, h) in [(320, 180), (255, 201)] {
            let mut s = settings(w, h);
            s.colour_bar = false;
            s.radius = 0.05;
            let img = render(&Splats::new(&[Vec3A::from(cam.target)], &[2.0]), &cam, &s).unwrap();
            let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
            for y in 0..h {
                for x in 0..w {
                    if img.get(x, y) != s.background {
                        n += 1.0;
                        sx += x as f64 + 0.5;
                        sy += y as f64 + 0.5;
                    }
                }
            }
            assert!(n >= 4.0, "the particle is visible");
            let (cx, cy) = (sx / n, sy / n);
            assert!(
                (cx - w as f64 / 2.0).abs() < 0.5 && (cy - h as f64 / 2.0).abs() < 0.5,
                "centroid ({cx}, {cy}) in {w}×{h}"
            );
        }
    }
}

#[test]
fn renders_are_byte_identical_across_runs_and_thread_counts() {
    let (x, speed) = water();
    let vort: Vec<f32> = x.iter().map(|p| (p.x * 7.0).sin().abs()).collect();
    let splats = Splats::new(&x, &speed).with_secondary(&vort, (0.5, 1.0), [255, 255, 255]);
    let s = settings(640, 360);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| render(&splats, &camera(), &s).unwrap().encode_png())
    };
    let one = on(1);
    let two = on(2);
    let two_again = on(2);
    let four = on(4);
    assert!(one == two, "1 and 2 threads differ");
    assert!(two == two_again, "two runs differ");
    assert!(one == four, "1 and 4 threads differ");
    // And the secondary scalar changed something (the test would pass trivially on a blank image).
    let plain = render(&Splats::new(&x, &speed), &camera(), &s)
        .unwrap()
        .encode_png();
    assert!(plain != one);
}

#[test]
fn stats_plots_decode_and_show_their_series() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("stats.csv");
    // stats.csv's columns without the energies: the energy plot must then be left out.
    let header: Vec<&str> = stats::HEADER
        .split(',')
        .filter(|c| !c.contains("energy"))
        .collect();
    let mut text = format!("{}\n", header.join(","));
    let cols = header.len();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (avg, max) = (col("avg_density_error_pct"), col("max_density_error_pct"));
    let (density_its, divergence_its) = (col("density_iterations"), col("divergence_iterations"));
    for step in 0..200 {
        let t = step as f64 * 0.002;
        let mut row = vec![0.0; cols];
        row[0] = step as f64;
        row[1] = t;
        row[2] = 0.002;
        row[avg] = 0.05 + 0.02 * (t * 30.0).sin();
        row[max] = 0.8 + 0.3 * (t * 10.0).cos();
        row[density_its] = (3 + step % 5) as f64;
        row[divergence_its] = (1 + step % 3) as f64;
        let line: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        text.push_str(&line.join(","));
        text.push('\n');
    }
    std::fs::write(&csv, &text).unwrap();
    let out = dir.path().join("preview");
    std::fs::create_dir(&out).unwrap();
    let written = plots::plot_stats(&csv, &out).unwrap();
    assert_eq!(
        written,
        vec![out.join("density_error.png"), out.join("iterations.png")]
    );
    assert!(
        !out.join("energy.png").exists(),
        "no energy columns, no energy plot"
    );
    for path in &written {
        let (w, h, _, bytes) = decode_with_png_crate(path);
        assert_eq!((w, h), plots::PLOT_SIZE);
        let img = RgbImage {
            width: w,
            height: h,
            data: bytes,
        };
        assert!(grey_variance(&img) > 50.0, "{} looks blank", path.display());
        for k in 0..2 {
            let c = plots::series_colour(k);
            let n = img.data.chunks(3).filter(|p| *p == c).count();
            assert!(n > 200, "{}: series {k} has {n} pixels", path.display());
        }
    }
    let (info, _) = common::read_png_outside(&written[0]);
    assert_eq!(info["width"], plots::PLOT_SIZE.0);

    // With energy columns, energy.png too.
    let mut lines = text.lines();
    let mut with_energy = format!(
        "{},kinetic_energy,potential_energy\n",
        lines.next().unwrap()
    );
    for (k, l) in lines.enumerate() {
        with_energy.push_str(&format!(
            "{l},{},{}\n",
            k as f64 * 0.1,
            100.0 - k as f64 * 0.1
        ));
    }
    std::fs::write(&csv, with_energy).unwrap();
    let written = plots::plot_stats(&csv, &out).unwrap();
    assert_eq!(written.len(), 3);
    written.iter().for_each(|p| keep(p));
    let energy = RgbImage::read_png(&out.join("energy.png")).unwrap();
    assert!(
        energy
            .data
            .chunks(3)
            .filter(|p| *p == plots::series_colour(1))
            .count()
            > 200
    );

    // A stats file without the needed columns is an error naming the column.
    std::fs::write(&csv, "time,foo\n0,1\n").unwrap();
    let err = plots::plot_stats(&csv, &out).unwrap_err().to_string();
    assert!(err.contains("avg_density_error_pct"), "{err}");
}

#[test]
fn contact_sheet_of_rendered_frames() {
    let dir = tempfile::tempdir().unwrap();
    let (x, speed) = water();
    let mut frames = Vec::new();
    for f in 1..=5 {
        let shifted: Vec<Vec3A> = x.iter().map(|p| *p + Vec3A::X * (f as f32 * 0.2)).collect();
        let img = render(
            &Splats::new(&shifted, &speed),
            &camera(),
            &settings(320, 180),
        )
        .unwrap();
        let path = dir.path().join(format!("frame_{f:04}.png"));
        img.write_png(&path).unwrap();
        frames.push((f, path));
    }
    let out = dir.path().join("contact_sheet.png");
    let layout = SheetLayout {
        columns: 3,
        tile_width: 160,
        gap: 4,
        background: [0, 0, 0],
    };
    write_contact_sheet(&out, &frames, &layout).unwrap();
    keep(&out);
    let sheet = RgbImage::read_png(&out).unwrap();
    assert_eq!((sheet.width, sheet.height), (4 + 3 * 164, 4 + 2 * 94));
    // Tiles differ from each other (the water moved) and the empty sixth slot is background.
    let tile = |k: u32| {
        let (x0, y0) = (4 + (k % 3) * 164, 4 + (k / 3) * 94);
        (0..90)
            .flat_map(|y| (0..160).map(move |x| (x, y)))
            .map(|(x, y)| sheet.get(x0 + x, y0 + y))
            .collect::<Vec<_>>()
    };
    assert_ne!(tile(0), tile(1));
    assert!(tile(5).iter().all(|p| *p == [0, 0, 0]));
    assert!(tile(4).iter().any(|p| *p != [0, 0, 0]));
}

/// The timing quoted in docs/preview.md: 59 319 particles (the 59K dam break's 39³ block at t = 0, and the
/// same particles spread into a wave along the tank) at 1280×720, median of 7 renders, plus PNG encoding.
/// `cargo test --release --test suite preview:: -- --ignored --nocapture render_time_59k`
#[test]
#[ignore]
fn render_time_59k() {
    let r = 0.0125f32;
    let mut block = Vec::new();
    for i in 0..39 {
        for j in 0..39 {
            for k in 0..39 {
                let p = Vec3A::new(i as f32, j as f32, k as f32) * (2.0 * r) + Vec3A::splat(r);
                block.push(p + Vec3A::new(-1.95, 0.05, -0.5));
            }
        }
    }
    // The same count scattered (seeded) under a wave crest across the tank.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(59);
    let wave: Vec<Vec3A> = (0..block.len())
        .map(|_| {
            let x: f32 = rng.gen_range(-1.95..1.95);
            let crest = 0.12 + 0.6 * (-((x - 0.8) / 0.45).powi(2)).exp();
            Vec3A::new(x, rng.gen_range(0.0..crest), rng.gen_range(-0.7..0.7))
        })
        .collect();
    let mut s = RenderSettings::new(1280, 720, r);
    s.range = (0.0, 4.0);
    for (name, x) in [("block at t = 0", &block), ("wave", &wave)] {
        let speed: Vec<f32> = x.iter().map(|p| (p.x + 1.95) * 1.1 + 2.0 * p.y).collect();
        let splats = Splats::new(x, &speed);
        let mut times = Vec::new();
        let mut img = None;
        for _ in 0..7 {
            let t = std::time::Instant::now();
            img = Some(render(&splats, &camera(), &s).unwrap());
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let img = img.unwrap();
        let t = std::time::Instant::now();
        let png = img.encode_png();
        let encode = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "{name}: {} particles, {}x{}, {} threads: render median {:.1} ms (min {:.1}, max {:.1}), \
             PNG encode {encode:.1} ms, {} KB",
            x.len(),
            s.width,
            s.height,
            rayon::current_num_threads(),
            times[3],
            times[0],
            times[6],
            png.len() / 1024
        );
        if let Ok(dir) = std::env::var("HYSPH_PREVIEW_KEEP") {
            let name = format!("time_{}.png", name.split(' ').next().unwrap());
            img.write_png(&Path::new(&dir).join(name)).unwrap();
        }
    }
}

/// The preview stage: `hysph preview` makes one PNG per frame that the outside reader decodes, not blank,
/// then the contact sheet and the stats plots, all listed in the manifest (the whole-run files as frame 0).
#[test]
fn the_preview_stage_makes_pictures_a_sheet_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = common::run(
        common::hysph()
            .arg("preview")
            .arg(common::root().join("tests/golden/tiny.toml"))
            .arg("--out")
            .arg(&out),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = out.join("tiny/preview");
    for frame in 1..=7 {
        let path = dir.join(format!("frame_{frame:04}.png"));
        let (info, pixels) = common::read_png_outside(&path);
        assert_eq!(
            (info["width"].as_u64(), info["height"].as_u64()),
            (Some(960), Some(540))
        );
        let img = RgbImage::decode_png(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!(img.data, pixels, "both decoders agree");
        assert!(grey_variance(&img) > 10.0, "frame {frame} is blank");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["complete"], true);
    let summary: Vec<&str> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["frame"] == 0)
        .map(|e| e["file"].as_str().unwrap())
        .collect();
    // stats.csv has energy columns (src/io/stats.rs), so the preview draws energy.png too.
    assert_eq!(
        summary,
        [
            "contact_sheet.png",
            "density_error.png",
            "energy.png",
            "iterations.png"
        ]
    );
    for f in summary {
        let img = RgbImage::decode_png(&std::fs::read(dir.join(f)).unwrap()).unwrap();
        assert!(grey_variance(&img) > 10.0, "{f} is blank");
    }
    let v = common::run(common::hysph().arg("verify").arg(&out));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
}

/// Thresholds low enough that the tiny scene's collapse makes diffuse particles from frame 3 on (hundreds
/// by frame 7).
const WHITEWATER: [&str; 4] = [
    "whitewater.seed=0",
    "whitewater.kinetic_energy=[0.05, 1.0]",
    "whitewater.trapped_air=[0.5, 4.0]",
    "whitewater.wave_crest=[0.5, 4.0]",
];

/// `hysph preview` of the tiny scene into `out` with `sets`; returns its stdout.
fn preview_tiny(out: &Path, sets: &[&str]) -> String {
    let mut cmd = common::hysph();
    cmd.arg("preview")
        .arg(common::root().join("tests/golden/tiny.toml"))
        .arg("--out")
        .arg(out);
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    let o = common::run(&mut cmd);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// With `[whitewater]`, `hysph preview` runs the whitewater stage first and draws the diffuse particles:
/// the pictures differ from those without it only by dots of the whitewater colours, where the spray and
/// foam project, and `whitewater_counts.png` is plotted; changing `[whitewater]` re-makes the preview.
#[test]
fn the_preview_draws_whitewater_and_plots_its_counts() {
    use hysph::pipeline::preview::{BUBBLE_COLOUR, FOAM_COLOUR};
    let tmp = tempfile::tempdir().unwrap();
    let (plain, ww) = (tmp.path().join("plain"), tmp.path().join("ww"));
    preview_tiny(&plain, &[]);
    let said = preview_tiny(&ww, &WHITEWATER);
    assert!(said.contains("whitewater: 7 frames"), "{said}");
    let picture = |out: &Path, f: usize| {
        RgbImage::read_png(&out.join(format!("tiny/preview/frame_{f:04}.png"))).unwrap()
    };
    // Frame 1 has no diffuse particles yet: the same picture.
    let frame1 = hysph::io::diffuse::read(&ww.join("tiny/whitewater/whitewater_0001.ply")).unwrap();
    assert!(frame1.is_empty());
    assert_eq!(picture(&plain, 1), picture(&ww, 1));

    let diffuse =
        hysph::io::diffuse::read(&ww.join("tiny/whitewater/whitewater_0007.ply")).unwrap();
    let (a, b) = (picture(&plain, 7), picture(&ww, 7));
    keep(&ww.join("tiny/preview/frame_0007.png"));
    // Where the spray and foam project (their bounding box on screen).
    let text = std::fs::read_to_string(common::root().join("tests/golden/tiny.toml")).unwrap();
    let cam = common::scene(&text, &WHITEWATER).scene.camera.unwrap();
    let on_screen: Vec<(f32, f32)> = diffuse
        .iter()
        .filter(|d| d.kind != hysph::whitewater::Kind::Bubble)
        .filter_map(|d| project(&cam, a.width, a.height, d.x))
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(on_screen.len() > 100, "{} spray and foam", on_screen.len());
    let (x0, x1) = on_screen
        .iter()
        .fold((f32::MAX, f32::MIN), |(l, h), p| (l.min(p.0), h.max(p.0)));
    let (y0, y1) = on_screen
        .iter()
        .fold((f32::MAX, f32::MIN), |(l, h), p| (l.min(p.1), h.max(p.1)));
    let white_in_box = |img: &RgbImage| {
        let (x0, x1) = (x0.max(0.0) as u32, (x1 as u32).min(img.width - 1));
        let (y0, y1) = (y0.max(0.0) as u32, (y1 as u32).min(img.height - 1));
        (y0..=y1)
            .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
            .filter(|&(x, y)| luma(img.get(x, y)) > 235.0)
            .count()
    };
    let (before, after) = (white_in_box(&a), white_in_box(&b));
    assert!(
        after > before + 500,
        "white pixels in the spray and foam's box: {before} without, {after} with"
    );
    // Nothing else changed: every pixel that differs is a dot's colour.
    let mut changed = 0;
    for (p, q) in a.data.chunks(3).zip(b.data.chunks(3)) {
        if p != q {
            changed += 1;
            assert!(q == FOAM_COLOUR || q == BUBBLE_COLOUR, "{p:?} became {q:?}");
        }
    }
    assert!(changed >= after - before, "{changed} pixels changed");

    // The counts plot: a PNG both decoders read, with a line per kind.
    let plot = ww.join("tiny/preview/whitewater_counts.png");
    keep(&plot);
    let (info, raw) = common::read_png_outside(&plot);
    assert_eq!(info["width"], plots::PLOT_SIZE.0);
    assert_eq!(info["height"], plots::PLOT_SIZE.1);
    let img = RgbImage::read_png(&plot).unwrap();
    assert_eq!(img.data, raw);
    for k in 0..3 {
        let n = img
            .data
            .chunks(3)
            .filter(|p| *p == plots::series_colour(k))
            .count();
        assert!(n > 200, "series {k} has {n} pixels");
    }
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(ww.join("tiny/preview/manifest.json")).unwrap(),
    )
    .unwrap();
    let whole: Vec<&str> = (m["frames"].as_array().unwrap().iter())
        .filter(|e| e["frame"] == 0)
        .map(|e| e["file"].as_str().unwrap())
        .collect();
    assert!(whole.contains(&"whitewater_counts.png"), "{whole:?}");
    assert!(!plain.join("tiny/preview/whitewater_counts.png").exists());

    // The same settings come from the cache; another seed re-makes the whitewater and the preview, not
    // the simulation.
    let again = preview_tiny(&ww, &WHITEWATER);
    assert!(again.contains("(0 made, 7 from the cache)"), "{again}");
    let mut reseeded = WHITEWATER.to_vec();
    reseeded[0] = "whitewater.seed=1";
    let changed = preview_tiny(&ww, &reseeded);
    assert!(changed.contains("7 frames (7 from the cache)"), "{changed}");
    assert!(
        changed.contains("whitewater: 7 frames (0 from the cache)"),
        "{changed}"
    );
    assert!(changed.contains("(7 made, 0 from the cache)"), "{changed}");
    let v = common::run(common::hysph().arg("verify").arg(&ww));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
}
