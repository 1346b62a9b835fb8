//! `hysph compare`: one scene run with several turbulence models (and micropolar forms and ν_t values), each
//! into its own cache folder `OUT/<scene>-<variant>/` through the simulation stage (so a killed comparison
//! resumes), optionally SPlisHSPlasH's plain DFSPH and its MicropolarModel_Bender2017 on the same scene
//! (`pipeline/peers/micropolar.py`, rerun each time), then plots of `frames.csv` (total and kinetic energy,
//! fluid enstrophy, mean |ω|) per variant, a picture of the same frame per hysph variant coloured by speed
//! and one coloured by |∇×v| (the preview renderer) and a table, written as a section of a Markdown report (docs/turbulence.md) with the
//! pictures beside it.

use super::report::Table;
use crate::pipeline::{layout, sim};
use crate::preview::{self, plots, RenderSettings, Splats};
use crate::scene::{self, LoadedScene};
use crate::sph::forces::{micropolar::Form, TurbulenceKind};
use anyhow::Context;
use std::fmt::Write;
use std::path::Path;

/// One run of the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    pub kind: TurbulenceKind,
    /// ν_t for micropolar variants.
    pub transfer: Option<f64>,
    /// The micropolar form, for micropolar variants (None: the scene's).
    pub form: Option<Form>,
}

impl Variant {
    /// The variants of `kinds`, micropolar once per form of `forms` (none: the scene's) and value of
    /// `transfers` (the first is the plain label).
    pub fn list(kinds: &[TurbulenceKind], transfers: &[f64], forms: &[Form]) -> Vec<Variant> {
        let forms: Vec<Option<Form>> = if forms.is_empty() {
            vec![None]
        } else {
            forms.iter().copied().map(Some).collect()
        };
        let mut out = Vec::new();
        for &kind in kinds {
            if kind == TurbulenceKind::Micropolar {
                for &form in &forms {
                    for &t in transfers {
                        out.push(Variant {
                            kind,
                            transfer: Some(t),
                            form,
                        });
                    }
                }
            } else {
                out.push(Variant {
                    kind,
                    transfer: None,
                    form: None,
                });
            }
        }
        out
    }

    /// A form other than the default adjoint one, as its name.
    fn form_name(&self) -> Option<String> {
        self.form.filter(|f| *f != Form::Adjoint).map(Form::name)
    }

    /// Folder and file label: `none`, `micropolar`, `micropolar-smoothed` (a form other than adjoint),
    /// `micropolar-nu_t-1` (ν_t other than 0.5).
    pub fn label(&self) -> String {
        let mut label = self.kind.name().to_string();
        if let Some(f) = self.form_name() {
            label = format!("{label}-{f}");
        }
        match self.transfer {
            Some(t) if t != 0.5 => format!("{label}-nu_t-{t}"),
            _ => label,
        }
    }

    /// The legend and table name.
    pub fn title(&self) -> String {
        let title = match self.transfer {
            Some(t) => format!("{} ν_t = {t}", self.kind.name()),
            None => self.kind.name().to_string(),
        };
        match self.form_name() {
            Some(f) => format!("{title}, {f}"),
            None => title,
        }
    }

    /// The scene overrides of this variant.
    pub fn sets(&self) -> Vec<String> {
        let mut s = vec![format!("simulation.turbulence={}", self.kind.name())];
        if let Some(t) = self.transfer {
            s.push(format!("simulation.transfer_coefficient={t}"));
        }
        if let Some(f) = self.form {
            s.push(format!("simulation.micropolar_form={}", f.name()));
        }
        s
    }
}

/// What to compare and where to write.
pub struct Options<'a> {
    pub scene: &'a Path,
    pub sets: &'a [String],
    pub variants: &'a [Variant],
    pub out: &'a Path,
    /// The Markdown report; pictures go into `<report without .md>/`.
    pub report: &'a Path,
    /// Time of the pictured frame (default: the last frame).
    pub picture_time: Option<f64>,
    /// Picture size, pixels.
    pub picture_size: (u32, u32),
    /// Also run SPlisHSPlasH on the scene: plain DFSPH and its micropolar model at the first micropolar
    /// variant's ν_t (0.5 without one).
    pub peer: bool,
}

/// The figures of one variant.
#[derive(Clone, Debug)]
pub struct Figures {
    pub title: String,
    pub particles: usize,
    pub steps: usize,
    pub ms_per_step: f64,
    pub total_start: f64,
    pub total_max: f64,
    pub total_end: f64,
    pub kinetic_end: f64,
    pub rotational_end: f64,
    /// `enstrophy` (the curl with the walls' term; NaN for a peer, which has no such measure).
    pub enstrophy_max: f64,
    pub enstrophy_end: f64,
    /// `enstrophy_fluid` (the curl over fluid–fluid pairs).
    pub enstrophy_fluid_max: f64,
    pub enstrophy_fluid_end: f64,
    pub mean_omega_end: f64,
    pub max_speed_end: f64,
    /// (time, value) per frame: total, kinetic, fluid enstrophy, mean |ω|.
    pub series: [Vec<(f64, f64)>; 4],
}

/// Plot size of the report, pixels (smaller than the preview's, to keep the committed PNGs small).
const PLOT_SIZE: (u32, u32) = (640, 360);

const SERIES: [(&str, &str, &str); 4] = [
    (
        "total_energy",
        "Total energy (kinetic + rotational + potential)",
        "energy (J)",
    ),
    ("kinetic_energy", "Linear kinetic energy", "energy (J)"),
    (
        "enstrophy_fluid",
        "Enstrophy Σ m |∇×v|², fluid–fluid pairs",
        "enstrophy (kg/s²)",
    ),
    ("mean_omega", "Mean micro-rotation |ω|", "|ω| (1/s)"),
];

/// Runs (or takes from the cache) every variant, then writes the plots, pictures and report section.
/// Returns the figures and the lines printed.
pub fn run(
    o: &Options,
    mut progress: impl FnMut(&str, &sim::FrameProgress),
) -> anyhow::Result<(Vec<Figures>, Vec<String>)> {
    let base = scene::load(o.scene, o.sets)?;
    let stem = base.name.clone();
    let pictures = o.report.with_extension("");
    std::fs::create_dir_all(&pictures)
        .with_context(|| format!("cannot create {}", pictures.display()))?;
    let mut figs = Vec::new();
    let mut picture_files = Vec::new();
    let mut vorticities = Vec::new();
    let mut picture_frame = 0;
    for v in o.variants {
        let mut sets = o.sets.to_vec();
        sets.extend(v.sets());
        sets.push(format!("name={stem}-{}", v.label()));
        let loaded = scene::load(o.scene, &sets)?;
        let label = v.title();
        let summary = sim::run(&loaded, o.out, |p| progress(&label, p))?;
        let f = figures(&summary.dir, &label)?;
        let s = &loaded.scene.simulation;
        let frames = layout::frame_count(s.end_time, s.fps);
        picture_frame = match o.picture_time {
            Some(t) => ((t * s.fps).round() as usize + 1).clamp(1, frames),
            None => frames,
        };
        let name = format!("{stem}_{}.png", v.label());
        let ply = summary.dir.join(layout::frame_name(picture_frame));
        let particles = crate::io::ply::read_particles(&ply)?;
        let speed = preview::render::speeds(&particles.v);
        let range = (0.0, crate::pipeline::preview::speed_max(&loaded));
        let path = pictures.join(&name);
        render_picture(&loaded, &particles.x, &speed, range, o.picture_size, &path)?;
        let w = vorticity(&loaded, &particles, &ply)?;
        vorticities.push((loaded.clone(), particles.x, w));
        picture_files.push((label, name));
        figs.push(f);
    }
    // The same frames coloured by |∇×v| on one range for all variants: the largest of their 99th
    // percentiles.
    let vorticity_max = vorticities
        .iter()
        .map(|(_, _, w)| percentile(w, 0.99))
        .fold(0.0f32, f32::max)
        .max(1e-6);
    let mut vorticity_files = Vec::new();
    for ((loaded, x, w), v) in vorticities.iter().zip(o.variants) {
        let name = format!("{stem}_{}_vorticity.png", v.label());
        render_picture(
            loaded,
            x,
            w,
            (0.0, vorticity_max),
            o.picture_size,
            &pictures.join(&name),
        )?;
        vorticity_files.push(name);
    }
    if o.peer {
        let s = &base.scene.simulation;
        let transfer = o.variants.iter().find_map(|v| v.transfer).unwrap_or(0.5);
        let work = o.out.join(format!("{stem}-splishsplash"));
        // SPlisHSPlasH steps by CFL alone: its spec is the scene's with that rule (hysph's own runs keep the
        // scene's, which differs only while a density solve takes more than 10 iterations a step).
        let mut sets = o.sets.to_vec();
        sets.push("simulation.time_step=cfl".into());
        let peer_scene = scene::load(o.scene, &sets)?;
        let peer = PeerSetup::write(&peer_scene, &work)?;
        for (t, title) in [
            (0.0, "SPlisHSPlasH DFSPH, none".to_string()),
            (
                transfer,
                format!("SPlisHSPlasH MicropolarModel_Bender2017 ν_t = {transfer}"),
            ),
        ] {
            figs.push(peer.figures(&peer_scene, t, s.end_time, s.fps, &title)?);
        }
    }
    let mut plot_files = Vec::new();
    for (k, (key, title, unit)) in SERIES.iter().enumerate() {
        let series: Vec<(&str, &[(f64, f64)])> = figs
            .iter()
            .map(|f| (f.title.as_str(), f.series[k].as_slice()))
            .collect();
        let name = format!("{stem}_{key}.png");
        let path = pictures.join(&name);
        plots::plot_series_image_sized(PLOT_SIZE, title, "time (s)", unit, &series)?
            .write_png(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        plot_files.push(name);
    }
    let lines = figure_lines(&figs);
    let (picture_titles, picture_files): (Vec<String>, Vec<String>) =
        picture_files.into_iter().unzip();
    let dir_name = pictures
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let files = ReportFiles {
        dir: &dir_name,
        plots: &plot_files,
        pictures: &picture_files,
        picture_titles: &picture_titles,
        vorticity_pictures: &vorticity_files,
        vorticity_max,
        frame: picture_frame,
    };
    let body = section(&base, o, &figs, &lines, &files);
    let old = std::fs::read_to_string(o.report).unwrap_or_else(|_| "# Turbulence\n".into());
    let new = super::report::replace_section(&old, &format!("compare-{stem}"), &body);
    crate::io::atomic::write_bytes(o.report, new.as_bytes())
        .with_context(|| format!("cannot write {}", o.report.display()))?;
    Ok((figs, lines))
}

/// Reads a finished variant's `frames.csv`, `stats.csv` and step timings (the sim folder `dir`).
fn figures(dir: &Path, title: &str) -> anyhow::Result<Figures> {
    let frames = plots::Table::read(&dir.join(layout::FRAMES_CSV))?;
    let stats = plots::Table::read(&dir.join(layout::STATS))?;
    let scene_dir = dir
        .parent()
        .context("a stage folder is inside its scene folder")?;
    let timings = plots::Table::read(&layout::timings_path(scene_dir, layout::SIM))?;
    let series = SERIES
        .iter()
        .map(|(key, _, _)| frames.points("time", key))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let last = |k: usize| series[k].last().map_or(f64::NAN, |p| p.1);
    let max = |k: usize| series[k].iter().map(|p| p.1).fold(f64::NAN, f64::max);
    let col = |t: &plots::Table, c: &str| -> anyhow::Result<Vec<f64>> {
        Ok(t.points("time", c)?.into_iter().map(|p| p.1).collect())
    };
    let ms = col(&timings, "ms_step")?;
    let rotational = col(&frames, "rotational_energy")?;
    let walls = col(&frames, "enstrophy")?;
    let speed = col(&stats, "max_speed")?;
    let particles = crate::io::ply::read_particles(&dir.join(layout::frame_name(1)))?
        .x
        .len();
    Ok(Figures {
        title: title.to_string(),
        particles,
        steps: ms.len(),
        ms_per_step: ms.iter().sum::<f64>() / ms.len().max(1) as f64,
        total_start: series[0].first().map_or(f64::NAN, |p| p.1),
        total_max: max(0),
        total_end: last(0),
        kinetic_end: last(1),
        rotational_end: rotational.last().copied().unwrap_or(f64::NAN),
        enstrophy_max: walls.iter().copied().fold(f64::NAN, f64::max),
        enstrophy_end: walls.last().copied().unwrap_or(f64::NAN),
        enstrophy_fluid_max: max(2),
        enstrophy_fluid_end: last(2),
        mean_omega_end: last(3),
        max_speed_end: speed.last().copied().unwrap_or(f64::NAN),
        series: series.try_into().expect("four series"),
    })
}

/// pipeline/peers/micropolar.py and the bench driver it imports, written into the peer's work folder.
const PEER_MICROPOLAR: &str = include_str!("../../pipeline/peers/micropolar.py");

/// SPlisHSPlasH's runs of one comparison: the Python that has it, and the driver and the scene's peer spec
/// written into the work folder.
struct PeerSetup {
    python: std::path::PathBuf,
    script: std::path::PathBuf,
    spec: std::path::PathBuf,
    work: std::path::PathBuf,
}

impl PeerSetup {
    /// Checks the installation and writes the drivers and `scene`'s peer spec (DFSPH, the same tolerances,
    /// CFL and walls) into `work`.
    fn write(scene: &LoadedScene, work: &Path) -> anyhow::Result<Self> {
        let python = super::peer::python();
        super::peer::prepare(&python, work)?;
        let script = work.join("micropolar.py");
        crate::io::atomic::write_bytes(&script, PEER_MICROPOLAR.as_bytes())?;
        let spec = work.join("spec.json");
        let text = serde_json::to_string_pretty(&super::peer::PeerSpec::of(&scene.scene, 2)?)?;
        crate::io::atomic::write_bytes(&spec, text.as_bytes())?;
        Ok(Self {
            python,
            script,
            spec,
            work: work.to_path_buf(),
        })
    }

    /// SPlisHSPlasH to `end` s, sampled at `fps`, with its MicropolarModel_Bender2017 at ν_t = `transfer`
    /// (0: no model), in `work/nu_t-<transfer>/`: its energies and fluid enstrophy per sample
    /// (pipeline/peers/micropolar.py).
    fn figures(
        &self,
        scene: &LoadedScene,
        transfer: f64,
        end: f64,
        fps: f64,
        title: &str,
    ) -> anyhow::Result<Figures> {
        let dir = self.work.join(format!("nu_t-{transfer}"));
        let out = std::process::Command::new(&self.python)
            .arg(&self.script)
            .arg("run")
            .arg(&self.spec)
            .arg(&dir)
            .args(["--end", &end.to_string(), "--fps", &fps.to_string()])
            .args(["--transfer", &transfer.to_string(), "--threads", "2"])
            .output()
            .with_context(|| format!("running {}", self.python.display()))?;
        anyhow::ensure!(
            out.status.success(),
            "the SPlisHSPlasH run failed: {} (its log: {})",
            String::from_utf8_lossy(&out.stderr).trim(),
            dir.join("log.txt").display()
        );
        peer_figures(scene, &dir, title)
    }
}

/// A peer run's figures from its `dir/samples.csv`.
fn peer_figures(scene: &LoadedScene, dir: &Path, title: &str) -> anyhow::Result<Figures> {
    let samples = plots::Table::read(&dir.join("samples.csv"))?;
    let series = ["total", "kinetic", "enstrophy"]
        .iter()
        .map(|k| samples.points("time", k))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let col = |k: &str| -> anyhow::Result<Vec<f64>> {
        Ok(samples
            .points("time", k)?
            .into_iter()
            .map(|p| p.1)
            .collect())
    };
    let mass = col("mass")?.first().copied().unwrap_or(f64::NAN);
    let r = scene.scene.simulation.particle_radius;
    let particle = scene.scene.simulation.rest_density * (2.0 * r).powi(3);
    let [total, kinetic, enstrophy]: [Vec<(f64, f64)>; 3] =
        series.try_into().expect("three series");
    let last = |s: &[(f64, f64)]| s.last().map_or(f64::NAN, |p| p.1);
    Ok(Figures {
        title: title.to_string(),
        particles: (mass / particle).round() as usize,
        steps: 0,
        ms_per_step: f64::NAN,
        total_start: total.first().map_or(f64::NAN, |p| p.1),
        total_max: total.iter().map(|p| p.1).fold(f64::NAN, f64::max),
        total_end: last(&total),
        kinetic_end: last(&kinetic),
        rotational_end: col("rotational")?.last().copied().unwrap_or(f64::NAN),
        enstrophy_max: f64::NAN,
        enstrophy_end: f64::NAN,
        enstrophy_fluid_max: enstrophy.iter().map(|p| p.1).fold(f64::NAN, f64::max),
        enstrophy_fluid_end: last(&enstrophy),
        mean_omega_end: f64::NAN,
        max_speed_end: f64::NAN,
        series: [total, kinetic, enstrophy, Vec::new()],
    })
}

/// A frame's particles at `x` from the scene's camera, coloured by `values` on `range` (both in scene
/// order), into `path`.
fn render_picture(
    scene: &LoadedScene,
    x: &[glam::Vec3A],
    values: &[f32],
    range: (f32, f32),
    size: (u32, u32),
    path: &Path,
) -> anyhow::Result<()> {
    let mut settings = RenderSettings::new(
        size.0,
        size.1,
        scene.scene.simulation.particle_radius as f32,
    );
    settings.range = range;
    settings.colormap = scene.scene.preview.colormap;
    let camera = scene.scene.camera.expect("the loader fills in the camera");
    let image = preview::render(&Splats::new(x, values), &camera, &settings)
        .with_context(|| format!("cannot render {}", path.display()))?;
    image
        .write_png(path)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// |∇×v| per particle (scene order) of the frame `p` (read from `ply`): the difference curl over fluid
/// neighbours (frames.csv's `enstrophy_fluid` curl) at the frame's positions and velocities, in the scene's
/// own boundaries, so that a run without a turbulence model, whose frames carry no `vorticity`, has it too.
fn vorticity(
    scene: &LoadedScene,
    p: &crate::io::ply::ParticleFrame,
    ply: &Path,
) -> anyhow::Result<Vec<f32>> {
    let mut sim = scene.build()?;
    anyhow::ensure!(
        sim.fluid.len() == p.x.len(),
        "{} has {} particles, the scene {}",
        ply.display(),
        p.x.len(),
        sim.fluid.len()
    );
    for (slot, &id) in sim.fluid.id.iter().enumerate() {
        sim.fluid.x[slot] = p.x[id as usize];
        sim.fluid.v[slot] = p.v[id as usize];
    }
    let fields = sim.current_density_and_vorticity();
    let magnitude: Vec<f32> = fields.fluid_curl.iter().map(|c| c.length()).collect();
    Ok(sim.fluid.in_scene_order(&magnitude))
}

/// The `q` quantile of `values` (0 for none).
fn percentile(values: &[f32], q: f64) -> f32 {
    let mut v: Vec<f32> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f32::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// One line per variant.
pub fn figure_lines(figs: &[Figures]) -> Vec<String> {
    figs.iter()
        .map(|f| {
            format!(
                "{}: {} particles, {} steps, {} ms/step; \
                 total energy {:.1} J → max {:.1} J → {:.1} J ({:+.1} %); \
                 kinetic {:.1} J, rotational {:.1} J at the end; \
                 enstrophy max {}, end {}; fluid enstrophy max {}, end {}; mean |ω| {} 1/s; max speed {} m/s",
                f.title,
                f.particles,
                steps(f),
                figure(f.ms_per_step, 1, false),
                f.total_start,
                f.total_max,
                f.total_end,
                100.0 * (f.total_end / f.total_start - 1.0),
                f.kinetic_end,
                f.rotational_end,
                figure(f.enstrophy_max, 4, true),
                figure(f.enstrophy_end, 4, true),
                figure(f.enstrophy_fluid_max, 4, true),
                figure(f.enstrophy_fluid_end, 4, true),
                figure(f.mean_omega_end, 3, false),
                figure(f.max_speed_end, 2, false)
            )
        })
        .collect()
}

/// The pictures beside the report: their folder (relative to the report), the plot files, one picture per
/// variant, and the frame pictured.
struct ReportFiles<'a> {
    dir: &'a str,
    plots: &'a [String],
    pictures: &'a [String],
    /// The variant of each picture (the peers have none).
    picture_titles: &'a [String],
    /// The same frames coloured by |∇×v| over fluid neighbours, on 0..`vorticity_max` 1/s.
    vorticity_pictures: &'a [String],
    vorticity_max: f32,
    frame: usize,
}

/// The run's step count, or "–" for a peer's (which counts none).
fn steps(f: &Figures) -> String {
    if f.ms_per_step.is_nan() {
        "–".to_string()
    } else {
        f.steps.to_string()
    }
}

/// `x` with `decimals` decimals (`scientific`: in e-notation), or "–" where there is no figure (NaN).
fn figure(x: f64, decimals: usize, scientific: bool) -> String {
    match (x.is_nan(), scientific) {
        (true, _) => "–".to_string(),
        (false, true) => format!("{x:.decimals$e}"),
        (false, false) => format!("{x:.decimals$}"),
    }
}

/// The report section of one scene's comparison: settings, the table, the plots and pictures, the lines.
fn section(
    base: &LoadedScene,
    o: &Options,
    figs: &[Figures],
    lines: &[String],
    files: &ReportFiles,
) -> String {
    let s = &base.scene.simulation;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Comparison: {} ({} s at {} fps)\n\nWritten by `hysph compare {}{}` ({} fluid particles; \
         solver {}; micropolar form \"{}\"). Energies and enstrophy per frame from each run's `frames.csv` (enstrophy: the curl with the \
         walls' term; fluid enstrophy: over fluid–fluid pairs, the measure SPlisHSPlasH's runs have too).\n",
        base.name,
        s.end_time,
        s.fps,
        o.scene.display(),
        o.sets.iter().map(|x| format!(" --set {x}")).collect::<String>(),
        figs.first().map_or(0, |f| f.particles),
        s.solver.name(),
        s.micropolar_form.name()
    );
    let mut table = Table::new(&[
        "variant",
        "steps",
        "ms/step",
        "total energy start J",
        "max J",
        "end J",
        "change",
        "kinetic end J",
        "rotational end J",
        "enstrophy max",
        "enstrophy end",
        "fluid enstrophy max",
        "fluid enstrophy end",
        "mean abs ω end 1/s",
        "max speed end m/s",
    ]);
    for f in figs {
        table.row(&[
            f.title.clone(),
            steps(f),
            figure(f.ms_per_step, 1, false),
            format!("{:.1}", f.total_start),
            format!("{:.1}", f.total_max),
            format!("{:.1}", f.total_end),
            format!("{:+.1} %", 100.0 * (f.total_end / f.total_start - 1.0)),
            format!("{:.1}", f.kinetic_end),
            format!("{:.1}", f.rotational_end),
            figure(f.enstrophy_max, 3, true),
            figure(f.enstrophy_end, 3, true),
            figure(f.enstrophy_fluid_max, 3, true),
            figure(f.enstrophy_fluid_end, 3, true),
            figure(f.mean_omega_end, 3, false),
            figure(f.max_speed_end, 2, false),
        ]);
    }
    md.push_str(&table.finish());
    md.push('\n');
    let dir = files.dir;
    for p in files.plots {
        let _ = writeln!(md, "![{p}]({dir}/{p})\n");
    }
    let _ = writeln!(
        md,
        "Frame {} (t = {:.2} s), coloured by speed (0 to {:.2} m/s), per variant:\n",
        files.frame,
        (files.frame - 1) as f64 / s.fps,
        crate::pipeline::preview::speed_max(base)
    );
    for (p, title) in files.pictures.iter().zip(files.picture_titles) {
        let _ = writeln!(md, "{title}:\n\n![{title}]({dir}/{p})\n");
    }
    let _ = writeln!(
        md,
        "The same frame coloured by |∇×v| (the curl over fluid neighbours; 0 to {:.1} 1/s, the largest \
         variant's 99th percentile), per variant:\n",
        files.vorticity_max
    );
    for (p, title) in files.vorticity_pictures.iter().zip(files.picture_titles) {
        let _ = writeln!(md, "{title}:\n\n![{title}, |∇×v|]({dir}/{p})\n");
    }
    let _ = writeln!(md, "Figure lines:\n\n```\n{}\n```", lines.join("\n"));
    md
}

/// Parses `--forms adjoint,smoothed` (micropolar forms by their scene names).
pub fn parse_forms(list: &[String]) -> anyhow::Result<Vec<Form>> {
    list.iter()
        .map(|s| {
            serde_json::from_value(serde_json::Value::String(s.trim().to_string())).map_err(|_| {
                anyhow::anyhow!(
                    "--forms {s}: expected one of adjoint, conservative, paper, smoothed"
                )
            })
        })
        .collect()
}

/// Parses `--turbulence none,vorticity_confinement,micropolar`.
pub fn parse_kinds(list: &[String]) -> anyhow::Result<Vec<TurbulenceKind>> {
    list.iter()
        .map(|s| {
            TurbulenceKind::parse(s.trim()).with_context(|| {
                let names: Vec<_> = crate::sph::forces::REGISTRY
                    .iter()
                    .filter(|r| r.turbulence.is_some())
                    .map(|r| r.name)
                    .collect();
                format!("--turbulence {s}: expected one of {}", names.join(", "))
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_and_labels() {
        let v = Variant::list(
            &[TurbulenceKind::None, TurbulenceKind::Micropolar],
            &[0.5, 1.0],
            &[],
        );
        let labels: Vec<String> = v.iter().map(|v| v.label()).collect();
        assert_eq!(labels, ["none", "micropolar", "micropolar-nu_t-1"]);
        assert_eq!(
            v[2].sets(),
            [
                "simulation.turbulence=micropolar",
                "simulation.transfer_coefficient=1"
            ]
        );
        let forms = parse_forms(&["adjoint".into(), " smoothed".into()]).unwrap();
        let v = Variant::list(&[TurbulenceKind::Micropolar], &[0.5], &forms);
        let labels: Vec<String> = v.iter().map(|v| v.label()).collect();
        assert_eq!(labels, ["micropolar", "micropolar-smoothed"]);
        assert_eq!(v[1].title(), "micropolar ν_t = 0.5, smoothed");
        assert_eq!(
            v[1].sets()[2],
            "simulation.micropolar_form=smoothed",
            "{:?}",
            v[1].sets()
        );
        assert_eq!(
            parse_forms(&["smooth".into()]).unwrap_err().to_string(),
            "--forms smooth: expected one of adjoint, conservative, paper, smoothed"
        );
        assert_eq!(
            parse_kinds(&["swirl".into()]).unwrap_err().to_string(),
            "--turbulence swirl: expected one of none, vorticity_confinement, micropolar"
        );
    }

    /// docs/turbulence.md keeps its format: the section of fixed figures, as the comparison wrote it before
    /// the lab had a table writer.
    #[test]
    fn the_report_section_keeps_its_format() {
        let base = crate::scene::parse(
            "name = \"small\"\n[simulation]\nparticle_radius = 0.02\nend_time = 0.2\nfps = 30.0\n\
             [container]\nmin = [-0.5, 0.0, -0.25]\nmax = [0.5, 0.8, 0.25]\n\
             [[fluid]]\nmin = [-0.5, 0.0, -0.2]\nmax = [-0.1, 0.4, 0.2]\n",
            "t.toml",
            Path::new("t.toml"),
            &[],
        )
        .unwrap();
        let f = |title: &str, k: f64| Figures {
            title: title.into(),
            particles: 729,
            steps: 50,
            ms_per_step: 1.234 * k,
            total_start: 100.12,
            total_max: 101.3 * k,
            total_end: 99.87 * k,
            kinetic_end: 20.3,
            rotational_end: 0.12,
            enstrophy_max: 1234.5 * k,
            enstrophy_end: 0.00123,
            enstrophy_fluid_max: 234.5 * k,
            enstrophy_fluid_end: 0.000123,
            mean_omega_end: 0.1234,
            max_speed_end: 2.345,
            series: Default::default(),
        };
        let figs = [f("none", 1.0), f("micropolar ν_t = 0.5", 1.1)];
        let sets = ["simulation.end_time=0.1".to_string()];
        let o = Options {
            scene: Path::new("s.toml"),
            sets: &sets,
            variants: &[],
            out: Path::new("out"),
            report: Path::new("docs/t.md"),
            picture_time: None,
            picture_size: (1, 1),
            peer: false,
        };
        let plots = ["a.png".to_string(), "b.png".into()];
        let pictures = ["c.png".to_string(), "d.png".into()];
        let titles = ["none".to_string(), "micropolar ν_t = 0.5".into()];
        let files = ReportFiles {
            dir: "t",
            plots: &plots,
            pictures: &pictures,
            picture_titles: &titles,
            vorticity_pictures: &["e.png".to_string(), "f.png".into()],
            vorticity_max: 12.34,
            frame: 7,
        };
        assert_eq!(
            section(&base, &o, &figs, &figure_lines(&figs), &files),
            include_str!("testdata/compare_section.md")
        );
    }
}
