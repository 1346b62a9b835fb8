//! Wave measurements on a run's particle frames (`hysph waves`): wave probes, zero-down-crossing wave
//! height and period, the spectral Hs and Tp, Goda and Suzuki's (1976) incident/reflected separation,
//! and the still water before the paddle starts. docs/waves.md, "Measuring waves".
//!
//! A probe's free-surface elevation at x is the highest fluid particle whose x lies within `half_width`
//! of the probe (across the whole tank width), plus r (the water's edge is r above its last particle),
//! minus the still-water level.

use crate::ocean::wavenumber;
use glam::Vec3A;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// η at a probe: the top of the highest particle within `half_width` of `x` along `axis`, minus `level`;
/// `None` when no particle is there.
pub fn elevation(
    positions: &[Vec3A],
    axis: usize,
    x: f64,
    half_width: f64,
    radius: f64,
    level: f64,
) -> Option<f64> {
    positions
        .iter()
        .filter(|p| (p[axis] as f64 - x).abs() <= half_width)
        .map(|p| p.y as f64)
        .fold(None, |m: Option<f64>, y| Some(m.map_or(y, |m| m.max(y))))
        .map(|y| y + radius - level)
}

/// The zero-down-crossing analysis of a record (about its mean).
#[derive(Clone, Debug, PartialEq)]
pub struct Crossings {
    /// Complete waves between the first and the last down-crossing.
    pub waves: usize,
    /// Mean crest-to-trough height H (m) and period T (s).
    pub mean_height: f64,
    pub mean_period: f64,
    /// The largest H, m.
    pub max_height: f64,
}

/// Zero-down-crossing waves of η(t) about its mean: each wave runs from one down-crossing (linearly
/// interpolated) to the next; its H is the record's maximum minus its minimum in between.
pub fn zero_down_crossing(t: &[f64], eta: &[f64]) -> Option<Crossings> {
    let n = eta.len().min(t.len());
    if n < 3 {
        return None;
    }
    let mean = eta[..n].iter().sum::<f64>() / n as f64;
    let e: Vec<f64> = eta[..n].iter().map(|v| v - mean).collect();
    let mut crossings = Vec::new();
    for i in 0..n - 1 {
        if e[i] > 0.0 && e[i + 1] <= 0.0 {
            let f = e[i] / (e[i] - e[i + 1]);
            crossings.push((i, t[i] + f * (t[i + 1] - t[i])));
        }
    }
    if crossings.len() < 2 {
        return None;
    }
    let (mut hs, mut ts) = (Vec::new(), Vec::new());
    for w in crossings.windows(2) {
        let (a, b) = (w[0].0 + 1, w[1].0 + 1);
        let seg = &e[a..=b];
        let hi = seg.iter().cloned().fold(f64::MIN, f64::max);
        let lo = seg.iter().cloned().fold(f64::MAX, f64::min);
        hs.push(hi - lo);
        ts.push(w[1].1 - w[0].1);
    }
    let k = hs.len() as f64;
    Some(Crossings {
        waves: hs.len(),
        mean_height: hs.iter().sum::<f64>() / k,
        mean_period: ts.iter().sum::<f64>() / k,
        max_height: hs.iter().cloned().fold(0.0, f64::max),
    })
}

/// One-sided Fourier amplitudes of a record about its mean: bin n at f = n/(N dt) has the complex
/// amplitude Z with η ≈ Σ Re(Z e^{iωt}) (Z = 2 X_n / N for 0 < n < N/2), so Σ |Z|²/2 = the variance.
fn amplitudes(eta: &[f64]) -> Vec<Complex64> {
    let n = eta.len();
    let mean = eta.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex64> = eta.iter().map(|&v| Complex64::new(v - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    buf.truncate(n.div_ceil(2));
    for z in &mut buf {
        *z *= 2.0 / n as f64;
    }
    buf
}

/// The spectral figures of a record.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectral {
    /// Hs = 4 √m0, m (m0 the record's variance, by Parseval the periodogram's sum).
    pub hs: f64,
    /// The period of the smoothed periodogram's peak, s (a bin: 1/Tp is known to ±df/2).
    pub tp: f64,
    /// The frequency resolution df = 1/(N dt), Hz.
    pub df: f64,
}

/// m0 and the peak period from the periodogram of η (uniform steps `dt`) smoothed by a running mean over
/// 2·`smooth` + 1 bins.
pub fn spectral(eta: &[f64], dt: f64, smooth: usize) -> Option<Spectral> {
    if eta.len() < 8 {
        return None;
    }
    let z = amplitudes(eta);
    let energy: Vec<f64> = z.iter().map(|z| z.norm_sqr() / 2.0).collect();
    let m0: f64 = energy[1..].iter().sum();
    let smoothed: Vec<f64> = (0..energy.len())
        .map(|i| {
            let (a, b) = (
                i.saturating_sub(smooth).max(1),
                (i + smooth).min(energy.len() - 1),
            );
            energy[a..=b].iter().sum::<f64>() / (b + 1 - a) as f64
        })
        .collect();
    let peak = (1..smoothed.len()).max_by(|&a, &b| smoothed[a].total_cmp(&smoothed[b]))?;
    let df = 1.0 / (eta.len() as f64 * dt);
    Some(Spectral {
        hs: 4.0 * m0.sqrt(),
        tp: 1.0 / (peak as f64 * df),
        df,
    })
}

/// Goda and Suzuki's (1976) two-probe separation.
#[derive(Clone, Debug, PartialEq)]
pub struct Separation {
    /// Variances of the incident and the reflected waves in the band, m².
    pub m0_incident: f64,
    pub m0_reflected: f64,
    /// Kr = √(m0_R / m0_I).
    pub reflection: f64,
    /// The band used, Hz, and how many bins it held.
    pub band: [f64; 2],
    pub bins: usize,
}

impl Separation {
    /// The height of a regular wave with the incident variance, 2 √(2 m0_I).
    pub fn incident_height(&self) -> f64 {
        2.0 * (2.0 * self.m0_incident).sqrt()
    }
}

/// Incident and reflected waves from two probes `spacing` apart along the waves' direction (probe 2
/// downstream), same sampling `dt`, over water of `depth`. Per Fourier bin with wavenumber k (linear
/// dispersion) and Δ = spacing, the probes see Z1 = I + R and Z2 = I e^{−ikΔ} + R e^{ikΔ}, so
/// I = (Z1 e^{ikΔ} − Z2)/(2i sin kΔ) and R = (Z2 − Z1 e^{−ikΔ})/(2i sin kΔ). Bins are used inside `band`
/// (Hz) where Goda and Suzuki's condition 0.1π ≤ kΔ ≤ 0.9π keeps sin kΔ away from 0.
pub fn goda_suzuki(
    eta1: &[f64],
    eta2: &[f64],
    dt: f64,
    spacing: f64,
    depth: f64,
    band: [f64; 2],
) -> Option<Separation> {
    let n = eta1.len().min(eta2.len());
    if n < 8 {
        return None;
    }
    let (z1, z2) = (amplitudes(&eta1[..n]), amplitudes(&eta2[..n]));
    let df = 1.0 / (n as f64 * dt);
    let (mut mi, mut mr, mut bins) = (0.0, 0.0, 0);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for b in 1..z1.len() {
        let f = b as f64 * df;
        if f < band[0] || f > band[1] {
            continue;
        }
        let kd = wavenumber(2.0 * PI * f, depth) * spacing;
        if !(0.1 * PI..=0.9 * PI).contains(&kd) {
            continue;
        }
        let e = Complex64::from_polar(1.0, kd);
        let denom = Complex64::new(0.0, 2.0 * kd.sin());
        let inc = (z1[b] * e - z2[b]) / denom;
        let refl = (z2[b] - z1[b] * e.conj()) / denom;
        mi += inc.norm_sqr() / 2.0;
        mr += refl.norm_sqr() / 2.0;
        bins += 1;
        lo = lo.min(f);
        hi = hi.max(f);
    }
    if bins == 0 || mi <= 0.0 {
        return None;
    }
    Some(Separation {
        m0_incident: mi,
        m0_reflected: mr,
        reflection: (mr / mi).sqrt(),
        band: [lo, hi],
        bins,
    })
}

/// What `hysph waves` measures.
pub struct Options {
    /// OUT/<scene>: holds scene.resolved.toml and sim/.
    pub dir: PathBuf,
    /// Probe positions along the waves' axis, m.
    pub probes: Vec<f64>,
    /// The window of the wave statistics, s (default: from the first wave maker's start + ramp + the
    /// time the group takes to the farthest probe, to the last frame).
    pub from: Option<f64>,
    pub to: Option<f64>,
    /// The probes' half width along the axis, × r (default 2).
    pub half_width: f64,
    /// Time series CSV (default OUT/<scene>/waves.csv); a plot of it goes beside it (.png).
    pub csv: Option<PathBuf>,
}

/// Every probe's record and figures, and the still water before the paddle.
pub struct Report {
    pub text: String,
}

fn frame_times(sim: &Path) -> anyhow::Result<Vec<(usize, f64)>> {
    let text = std::fs::read_to_string(sim.join("frames.csv"))?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let mut it = l.split(',');
            Some((it.next()?.parse().ok()?, it.next()?.parse().ok()?))
        })
        .collect())
}

/// Reads every frame of `o.dir`, writes the probes' time series and returns the figures as text.
pub fn measure(o: &Options) -> anyhow::Result<Report> {
    use anyhow::Context;
    let scene = resolved_scene(&o.dir)?.scene;
    let wm = scene
        .wave_maker
        .first()
        .context("the scene has no [[wave_maker]]")?;
    let r = scene.simulation.particle_radius;
    let (axis, sign) = wm.direction.axis_sign();
    let level = wm.level;
    let depth = level - scene.container.min[1];
    let (target_h, target_t) = match wm.wave {
        crate::scene::schema::WaveSpec::Regular { height, period, .. } => (height, period),
        crate::scene::schema::WaveSpec::Jonswap { hs, tp, .. } => (hs, tp),
        _ => anyhow::bail!("the wave maker makes no waves"),
    };
    let sim = o.dir.join(crate::pipeline::layout::SIM);
    let frames = frame_times(&sim)?;
    anyhow::ensure!(frames.len() >= 8, "{}: fewer than 8 frames", sim.display());
    let dt = frames[1].1 - frames[0].1;
    let mut t = Vec::new();
    let mut eta: Vec<Vec<f64>> = vec![Vec::new(); o.probes.len()];
    let mut still = Vec::new();
    for_each_frame(&o.dir, |time, p| {
        t.push(time);
        for (k, &x) in o.probes.iter().enumerate() {
            eta[k].push(elevation(&p.x, axis, x, o.half_width * r, r, level).unwrap_or(f64::NAN));
        }
        if time >= 0.5 && time <= wm.start + 1e-9 {
            let mean = p.v.iter().map(|v| v.length() as f64).sum::<f64>() / p.v.len() as f64;
            still.push((time, mean));
        }
    })?;
    let omega = 2.0 * PI / target_t;
    let k = wavenumber(omega, depth);
    let cg = crate::ocean::dispersion(k, depth).1;
    let length = 2.0 * PI / k;
    let rest = match wm.direction.axis_sign().1 > 0.0 {
        true => wm.cuboid.max[axis],
        false => wm.cuboid.min[axis],
    };
    let far = o
        .probes
        .iter()
        .map(|x| sign * (x - rest))
        .fold(0.0, f64::max);
    let from = o.from.unwrap_or(wm.start + wm.ramp + far / cg);
    let to = o.to.unwrap_or(f64::INFINITY);
    let window: Vec<usize> = (0..t.len())
        .filter(|&i| t[i] >= from && t[i] <= to)
        .collect();
    anyhow::ensure!(
        window.len() >= 8,
        "fewer than 8 frames in the window {from} .. {to} s"
    );

    let mut csv = String::from("time");
    for x in &o.probes {
        write!(csv, ",eta_{x}").unwrap();
    }
    csv.push('\n');
    for i in 0..t.len() {
        write!(csv, "{:.6}", t[i]).unwrap();
        for e in &eta {
            write!(csv, ",{:.6}", e[i]).unwrap();
        }
        csv.push('\n');
    }
    let csv_path = o.csv.clone().unwrap_or_else(|| o.dir.join("waves.csv"));
    std::fs::write(&csv_path, csv)
        .with_context(|| format!("cannot write {}", csv_path.display()))?;
    // And a plot of the records beside it.
    let names: Vec<String> = o.probes.iter().map(|x| format!("x = {x} m")).collect();
    let points: Vec<Vec<(f64, f64)>> = eta
        .iter()
        .map(|e| t.iter().copied().zip(e.iter().copied()).collect())
        .collect();
    let series: Vec<(&str, &[(f64, f64)])> = names
        .iter()
        .zip(&points)
        .map(|(n, p)| (n.as_str(), p.as_slice()))
        .collect();
    let plot_path = csv_path.with_extension("png");
    crate::preview::plots::plot_series(
        &plot_path,
        "free-surface elevation at the probes",
        "t (s)",
        "eta (m)",
        &series,
    )?;

    let mut text = String::new();
    let wt: Vec<f64> = window.iter().map(|&i| t[i]).collect();
    let (t0, t1) = (wt[0], wt[wt.len() - 1]);
    writeln!(
        text,
        "target H = {target_h} m, T = {target_t} s over d = {depth} m: L = {length:.4} m, kd = {:.3}, \
         group velocity {cg:.3} m/s; window {t0:.3} .. {t1:.3} s ({:.1} periods, {} frames at {:.4} s); \
         time series in {} (plot beside it, .png)",
        k * depth,
        (t1 - t0) / target_t,
        wt.len(),
        dt,
        csv_path.display()
    )
    .unwrap();
    let mut records = Vec::new();
    for (k_, &x) in o.probes.iter().enumerate() {
        let e: Vec<f64> = window.iter().map(|&i| eta[k_][i]).collect();
        if e.iter().any(|v| !v.is_finite()) {
            writeln!(text, "probe x = {x}: dry in the window").unwrap();
            continue;
        }
        let zc = zero_down_crossing(&wt, &e);
        let sp = spectral(&e, dt, 2);
        match (zc, sp) {
            (Some(z), Some(s)) => writeln!(
                text,
                "probe x = {x} m ({:.2} L from the paddle): {} waves, mean H = {:.4} m ({:+.1} %), \
                 mean T = {:.4} s ({:+.2} %), max H = {:.4} m; spectral Hs = {:.4} m, Tp = {:.4} s \
                 (df = {:.3} Hz)",
                sign * (x - rest) / length,
                z.waves,
                z.mean_height,
                100.0 * (z.mean_height / target_h - 1.0),
                z.mean_period,
                100.0 * (z.mean_period / target_t - 1.0),
                z.max_height,
                s.hs,
                s.tp,
                s.df
            )
            .unwrap(),
            _ => writeln!(text, "probe x = {x}: no complete wave in the window").unwrap(),
        }
        records.push((x, e));
    }
    // Goda–Suzuki on consecutive probe pairs whose spacing suits the peak (0.1π ≤ kΔ ≤ 0.9π).
    for pair in records.windows(2) {
        let ((x1, e1), (x2, e2)) = (&pair[0], &pair[1]);
        let spacing = sign * (x2 - x1);
        let f = 1.0 / target_t;
        if let Some(s) = goda_suzuki(e1, e2, dt, spacing, depth, [0.5 * f, 1.5 * f]) {
            writeln!(
                text,
                "probes {x1}, {x2} (Δ = {:.3} L): incident H = {:.4} m ({:+.1} %), Kr = {:.3} \
                 (band {:.3} .. {:.3} Hz, {} bins)",
                spacing / length,
                s.incident_height(),
                100.0 * (s.incident_height() / target_h - 1.0),
                s.reflection,
                s.band[0],
                s.band[1],
                s.bins
            )
            .unwrap();
        }
    }
    if !still.is_empty() {
        let mean = still.iter().map(|s| s.1).sum::<f64>() / still.len() as f64;
        let max = still.iter().map(|s| s.1).fold(0.0, f64::max);
        writeln!(
            text,
            "still water 0.5 .. {} s: mean particle speed {:.3} cm/s (frame means up to {:.3} cm/s, {} frames)",
            wm.start,
            100.0 * mean,
            100.0 * max,
            still.len()
        )
        .unwrap();
    }
    Ok(Report { text })
}

/// The scene of a cache folder `dir` (its resolved scene file).
fn resolved_scene(dir: &Path) -> anyhow::Result<crate::scene::LoadedScene> {
    use anyhow::Context;
    let resolved = dir.join(crate::pipeline::layout::RESOLVED_SCENE);
    crate::scene::load(&resolved, &[])
        .with_context(|| format!("cannot read {}", resolved.display()))
}

/// Every frame of the run in `dir` with its time, read in order.
fn for_each_frame(
    dir: &Path,
    mut f: impl FnMut(f64, &crate::io::ply::ParticleFrame),
) -> anyhow::Result<()> {
    use anyhow::Context;
    let sim = dir.join(crate::pipeline::layout::SIM);
    for (frame, time) in frame_times(&sim)? {
        let path = sim.join(crate::pipeline::layout::frame_name(frame));
        let p = crate::io::ply::read_particles(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        f(time, &p);
    }
    Ok(())
}

/// The SPH surface against the `[ocean]` at points (x, z), over one run.
struct AgainstOcean {
    /// Per point, RMS(η_SPH − η_ocean), m, and the samples it is over.
    rms: Vec<(f64, usize)>,
    /// Per point, RMS(η_SPH) and RMS(η_ocean) over the same samples, m.
    heights: Vec<(f64, f64)>,
    /// RMS over all points' samples, m.
    all: f64,
    count: usize,
    /// When the comparison starts (the target's start + ramp), s; the frames before the start that gave
    /// the settled level.
    from: f64,
    start: f64,
    settled_frames: usize,
    hs: f64,
}

/// At each of `points`, the SPH surface's elevation (the highest particle within 2r in x and z, plus r,
/// about the level the point saw before the target started: the settled water) against the elevation
/// of the waves the bands or the guide follow (scene::ocean::kinematics, ramped as they ramp them), over
/// the frames from the target's start + ramp on (up to `to`, s, if given).
fn against_ocean(dir: &Path, points: &[[f64; 2]], to: Option<f64>) -> anyhow::Result<AgainstOcean> {
    use crate::scene::schema::WaveSpec;
    use anyhow::Context;
    let scene = resolved_scene(dir)?.scene;
    let ocean = scene.ocean.as_ref().context("the scene has no [ocean]")?;
    let (start, ramp) = match scene
        .relaxation_zone
        .iter()
        .find(|z| z.target == WaveSpec::Ocean)
    {
        Some(z) => (z.start, z.ramp),
        None => match &scene.guide {
            Some(g) if crate::scene::guide::follows_ocean(&scene) => (g.start, g.ramp),
            _ => anyhow::bail!("neither a [[relaxation_zone]] nor the [guide] follows the ocean"),
        },
    };
    let kin = crate::scene::ocean::kinematics(ocean);
    let hs = crate::scene::ocean::spectrum(ocean).hs();
    let r = scene.simulation.particle_radius;
    let mut records: Vec<Vec<(f64, f64)>> = vec![Vec::new(); points.len()];
    for_each_frame(dir, |time, p| {
        for (k, q) in points.iter().enumerate() {
            let top =
                p.x.iter()
                    .filter(|x| {
                        (x.x as f64 - q[0]).abs() <= 2.0 * r && (x.z as f64 - q[1]).abs() <= 2.0 * r
                    })
                    .map(|x| x.y as f64)
                    .fold(f64::NAN, f64::max);
            records[k].push((time, top + r - ocean.level));
        }
    })?;
    let (mut sum, mut count, mut settled_frames) = (0.0, 0usize, 0usize);
    let (mut rms, mut heights) = (Vec::new(), Vec::new());
    for (q, rec) in points.iter().zip(&records) {
        let before: Vec<f64> = rec
            .iter()
            .filter(|(t, e)| *t < start && e.is_finite())
            .map(|&(_, e)| e)
            .collect();
        anyhow::ensure!(
            !before.is_empty(),
            "no frame before the target starts at {start} s to measure the settled level"
        );
        settled_frames = before.len();
        let settled = before.iter().sum::<f64>() / before.len() as f64;
        let (mut own, mut n, mut sph, mut sea) = (0.0, 0usize, 0.0, 0.0);
        let to = to.unwrap_or(f64::INFINITY);
        for &(t, e) in rec
            .iter()
            .filter(|(t, e)| *t >= start + ramp && *t <= to && e.is_finite())
        {
            let s = crate::scene::waves::ramp_factor(t, start, ramp);
            let target = s * kin.elevation(q[0], q[1], t);
            let d = (e - settled) - target;
            own += d * d;
            sph += (e - settled) * (e - settled);
            sea += target * target;
            n += 1;
        }
        sum += own;
        count += n;
        let mean = |x: f64| (x / n.max(1) as f64).sqrt();
        rms.push((mean(own), n));
        heights.push((mean(sph), mean(sea)));
    }
    anyhow::ensure!(
        count > 0,
        "no frame after the target's ramp ({} s)",
        start + ramp
    );
    Ok(AgainstOcean {
        rms,
        heights,
        all: (sum / count as f64).sqrt(),
        count,
        from: start + ramp,
        start,
        settled_frames,
        hs,
    })
}

/// The seam between the near and the far field (docs/waves.md's target: RMS ≤ 5 % of Hs with a guide,
/// 10 % with bands alone): [`against_ocean`] at points every 2h along the inner edges of the bands that
/// follow the `[ocean]` (the edges of scene::ocean::inner_region). Returns the report's line.
pub fn seam(dir: &Path, to: Option<f64>) -> anyhow::Result<String> {
    use crate::scene::schema::WaveSpec;
    let scene = resolved_scene(dir)?.scene;
    let h = scene.simulation.support_factor * scene.simulation.particle_radius;
    let inner = crate::scene::ocean::inner_region(&scene);
    let mut points = Vec::new();
    for z in scene
        .relaxation_zone
        .iter()
        .filter(|z| z.target == WaveSpec::Ocean)
    {
        let (axis, sign) = z.wall.axis_sign();
        // The edge: the inner rectangle's side towards this wall, across the other horizontal axis.
        let (a, b) = if axis == 0 { (0, 1) } else { (1, 0) };
        let at = if sign > 0.0 {
            inner.max[a]
        } else {
            inner.min[a]
        };
        let n = ((inner.max[b] - inner.min[b]) / (2.0 * h)).floor().max(1.0) as usize;
        for i in 0..=n {
            let s = inner.min[b] + (inner.max[b] - inner.min[b]) * i as f64 / n as f64;
            points.push(if axis == 0 { [at, s] } else { [s, at] });
        }
    }
    anyhow::ensure!(
        !points.is_empty(),
        "no [[relaxation_zone]] follows the ocean"
    );
    let m = against_ocean(dir, &points, to)?;
    Ok(format!(
        "seam: {} points along the bands' inner edges, {} samples from t = {} s; settled level from {} \
         frames before {} s; RMS(η_SPH − η_ocean) = {:.4} m = {:.1} % of Hs = {:.3} m\n",
        points.len(),
        m.count,
        m.from,
        m.settled_frames,
        m.start,
        m.all,
        100.0 * m.all / m.hs,
        m.hs
    ))
}

/// How well the SPH surface follows the `[ocean]` at the points (x, z) (the guide's target: RMS within
/// 5 % of Hs upstream of the rock): [`against_ocean`] there, with the RMS elevation of each (4 RMS η is
/// the wave's significant height there). Returns a line per point.
pub fn follow(dir: &Path, points: &[[f64; 2]], to: Option<f64>) -> anyhow::Result<String> {
    let m = against_ocean(dir, points, to)?;
    let mut out = String::new();
    for ((q, (rms, n)), (sph, sea)) in points.iter().zip(&m.rms).zip(&m.heights) {
        let _ = writeln!(
            out,
            "follow ({}, {}): {n} samples from t = {} s; RMS(η_SPH − η_ocean) = {rms:.4} m = {:.1} % of \
             Hs = {:.3} m; RMS η_SPH {sph:.4} m, RMS η_ocean {sea:.4} m",
            q[0],
            q[1],
            m.from,
            100.0 * rms / m.hs,
            m.hs
        );
    }
    Ok(out)
}

/// The run-up on the solids: in each frame from `from` s on (up to `to`, s, if given), the top of the highest fluid particle
/// within 3r of the guide's static solids (all static solids without a guide), above the still level
/// (the `[ocean]`'s, or the guide's). Returns the line: the largest and the mean of the frames' run-ups.
pub fn runup(dir: &Path, from: f64, to: Option<f64>) -> anyhow::Result<String> {
    use anyhow::Context;
    let ls = resolved_scene(dir)?;
    let scene = &ls.scene;
    let names = scene.guide.as_ref().and_then(|g| g.solids.clone());
    let solids = crate::scene::guide::select(scene, names.as_deref())
        .map_err(|(k, what)| anyhow::anyhow!("guide.solids[{k}]: {what}"))?;
    let level = (scene.guide.as_ref())
        .and_then(|g| crate::scene::guide::level(scene, g))
        .or(scene.ocean.as_ref().map(|o| o.level))
        .context("neither the [guide] nor the [ocean] gives a still level")?;
    let r = scene.simulation.particle_radius;
    let near = (3.0 * r) as f32;
    let distance = crate::scene::guide::static_distance(&ls, &solids, 2.0 * near)?;
    let mut tops = Vec::new();
    for_each_frame(dir, |time, p| {
        if time >= from && time <= to.unwrap_or(f64::INFINITY) {
            let top = (p.x.iter())
                .filter(|&&x| distance(x) <= near)
                .map(|x| x.y as f64)
                .fold(f64::NAN, f64::max);
            tops.push(top + r - level);
        }
    })?;
    let tops: Vec<f64> = tops.into_iter().filter(|t| t.is_finite()).collect();
    anyhow::ensure!(
        !tops.is_empty(),
        "no frame from {from} s on has water at the solids"
    );
    let max = tops.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let mean = tops.iter().sum::<f64>() / tops.len() as f64;
    Ok(format!(
        "run-up: {} frames from t = {from} s, water within 3r of {} solids; highest {max:.4} m above the \
         still level, mean of the frames' highest {mean:.4} m\n",
        tops.len(),
        solids.len()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_crossing_of_a_sine_gives_its_height_and_period() {
        let (h, period, dt) = (0.06, 0.8, 0.01);
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * dt).collect();
        let eta: Vec<f64> = t
            .iter()
            .map(|t| 0.5 * h * (2.0 * PI * t / period + 0.3).sin() + 0.2)
            .collect();
        let z = zero_down_crossing(&t, &eta).unwrap();
        assert_eq!(z.waves, 12); // down-crossings at 0.362 + 0.8 n s, n = 0 … 12
        assert!(
            (z.mean_period / period - 1.0).abs() < 1e-3,
            "{}",
            z.mean_period
        );
        // Sampled at 80 points a period, the sampled peak is within cos(π/80) of the crest.
        assert!((z.mean_height / h - 1.0).abs() < 1e-3, "{}", z.mean_height);
        let s = spectral(&eta, dt, 2).unwrap();
        assert!((s.hs / (h * 2.0f64.sqrt()) - 1.0).abs() < 0.02, "{}", s.hs);
        // The peak is a bin: within half the resolution 1/(N dt) of 1/T.
        let df = 1.0 / (eta.len() as f64 * dt);
        assert!(
            (1.0 / s.tp - 1.0 / period).abs() <= 0.5 * df + 1e-12,
            "{}",
            s.tp
        );
    }

    #[test]
    fn goda_suzuki_recovers_the_reflection() {
        // Incident a = 0.03 and reflected 0.3 × that, phase 1.1, on bin-exact frequencies; two probes
        // 0.25 m apart in 0.3 m of water.
        let (depth, dt, n) = (0.3, 0.02, 1000);
        let spacing = 0.25;
        let mut e1 = vec![0.0; n];
        let mut e2 = vec![0.0; n];
        for (m, (a, kr)) in [(16usize, (0.03, 0.3)), (20, (0.02, 0.5))] {
            let f = m as f64 / (n as f64 * dt);
            let w = 2.0 * PI * f;
            let k = wavenumber(w, depth);
            for i in 0..n {
                let t = i as f64 * dt;
                for (x, e) in [(1.0, &mut e1), (1.0 + spacing, &mut e2)] {
                    e[i] += a * (k * x - w * t).cos() + kr * a * (k * x + w * t + 1.1).cos();
                }
            }
        }
        let s = goda_suzuki(&e1, &e2, dt, spacing, depth, [0.0, 10.0]).unwrap();
        let (mi, mr) = (
            0.03f64.powi(2) / 2.0 + 0.02f64.powi(2) / 2.0,
            (0.3f64 * 0.03).powi(2) / 2.0 + (0.5f64 * 0.02).powi(2) / 2.0,
        );
        assert!((s.m0_incident / mi - 1.0).abs() < 1e-9, "{}", s.m0_incident);
        assert!(
            (s.reflection - (mr / mi).sqrt()).abs() < 1e-9,
            "{}",
            s.reflection
        );
        // A probe order or direction mix-up would swap incident and reflected: check it does not.
        let swapped = goda_suzuki(&e2, &e1, dt, spacing, depth, [0.0, 10.0]).unwrap();
        assert!(swapped.reflection > 1.0);
    }

    #[test]
    fn a_probe_sees_the_highest_particle_plus_r() {
        let p = vec![
            Vec3A::new(1.0, 0.2, 0.0),
            Vec3A::new(1.005, 0.25, 0.02),
            Vec3A::new(1.2, 0.4, 0.0),
        ];
        let e = elevation(&p, 0, 1.0, 0.01, 0.005, 0.25).unwrap();
        assert!((e - 0.005).abs() < 1e-6);
        assert_eq!(elevation(&p, 0, 2.0, 0.01, 0.005, 0.25), None);
    }
}
