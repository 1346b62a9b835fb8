//! The pipeline's stages in one ordered table, [`STAGES`]: what `hysph run` runs (in this order), what
//! `status`, `verify` and `clean --stage` go over, the names the manifests record and the jobs the farm
//! script writes. One word per stage for its module, cache folder ([`super::layout`]), manifest and docs.

use super::frames::FrameStage;
use super::layout;

/// How a stage is run.
#[derive(Clone, Copy)]
pub enum Kind {
    /// The scene's particles at t = 0 ([`super::import::ensure`]).
    Import,
    /// The time stepping, resumable from checkpoints ([`super::sim::run`]).
    Sim,
    /// The diffuse particles, frame after frame from the finished simulation, resumable
    /// ([`super::whitewater::run`]); only scenes with a `[whitewater]` section use it.
    Whitewater,
    /// One file set per simulation frame ([`super::frames::run`]).
    PerFrame(&'static dyn FrameStage),
}

/// One stage of the pipeline.
pub struct Stage {
    /// The stage's name: its module, its `hysph` command, its folder under `OUT/<scene>/`, its manifest's `stage`.
    pub name: &'static str,
    /// The stage whose output it reads (and whose key enters its own), if any.
    pub upstream: Option<&'static str>,
    /// The scene's top-level sections this stage reads and no stage upstream of it does: they enter this
    /// stage's key and are left out of the simulation's, so changing them never re-runs a bake.
    pub sections: &'static [&'static str],
    pub kind: Kind,
}

impl Stage {
    /// The per-frame implementation, for a per-frame stage.
    pub fn per_frame(&self) -> Option<&'static dyn FrameStage> {
        match self.kind {
            Kind::PerFrame(f) => Some(f),
            Kind::Import | Kind::Sim | Kind::Whitewater => None,
        }
    }
}

/// Every stage, in pipeline order.
pub static STAGES: [Stage; 7] = [
    Stage {
        name: layout::IMPORT,
        upstream: None,
        sections: &[],
        kind: Kind::Import,
    },
    Stage {
        name: layout::SIM,
        upstream: Some(layout::IMPORT),
        sections: &[],
        kind: Kind::Sim,
    },
    Stage {
        name: layout::WHITEWATER,
        upstream: Some(layout::SIM),
        sections: &["whitewater"],
        kind: Kind::Whitewater,
    },
    Stage {
        name: layout::SURFACE,
        upstream: Some(layout::SIM),
        sections: &["surface"],
        kind: Kind::PerFrame(&super::surface::Surface),
    },
    Stage {
        name: layout::VDB,
        upstream: Some(layout::SIM),
        sections: &["export"],
        kind: Kind::PerFrame(&super::vdb::Vdb),
    },
    Stage {
        name: layout::PREVIEW,
        upstream: Some(layout::SIM),
        sections: &["preview", "camera"],
        kind: Kind::PerFrame(&super::preview::Preview),
    },
    Stage {
        name: layout::OCEAN,
        upstream: Some(layout::SIM),
        // `[ocean]` stays in the simulation's key only when a relaxation zone follows the ocean
        // (`sim::cache_key`).
        sections: &["ocean"],
        kind: Kind::PerFrame(&super::ocean::Ocean),
    },
];

/// The stage called `name`.
pub fn find(name: &str) -> Option<&'static Stage> {
    STAGES.iter().find(|s| s.name == name)
}

/// The per-frame stages, in the order `hysph run` runs them (each reads only the simulation); those a
/// scene does not use ([`FrameStage::used_by`]) are skipped by `run`, `status` and the farm scripts.
pub fn frame_stages() -> impl Iterator<Item = &'static dyn FrameStage> {
    STAGES.iter().filter_map(Stage::per_frame)
}

/// The sections of every stage after `name` in [`STAGES`]: what `name`'s key leaves out.
pub fn sections_after(name: &str) -> impl Iterator<Item = &'static str> + use<'_> {
    STAGES
        .iter()
        .skip_while(move |s| s.name != name)
        .skip(1)
        .flat_map(|s| s.sections.iter().copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names are unique, every upstream comes earlier, and each per-frame stage answers to its own name.
    #[test]
    fn the_table_is_ordered_and_consistent() {
        for (i, s) in STAGES.iter().enumerate() {
            assert_eq!(find(s.name).map(|f| f.name), Some(s.name));
            if let Some(up) = s.upstream {
                assert!(STAGES[..i].iter().any(|e| e.name == up), "{}", s.name);
            }
            if let Some(f) = s.per_frame() {
                assert_eq!(f.name(), s.name);
            }
        }
        let names: Vec<_> = STAGES.iter().map(|s| s.name).collect();
        assert_eq!(
            names,
            [
                "import",
                "sim",
                "whitewater",
                "surface",
                "vdb",
                "preview",
                "ocean"
            ]
        );
        let later: Vec<_> = sections_after(layout::SIM).collect();
        assert_eq!(
            later,
            [
                "whitewater",
                "surface",
                "export",
                "preview",
                "camera",
                "ocean"
            ]
        );
    }
}
