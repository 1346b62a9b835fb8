//! `hysph assets`: the generated meshes written as OBJ files.

use anyhow::Context;
use std::path::PathBuf;

/// `hysph assets`' arguments.
#[derive(clap::Args)]
pub struct AssetsArgs {
    /// Folder for the .obj files.
    #[arg(long, default_value = "assets/meshes")]
    pub out: PathBuf,
}

/// Writes the lighthouse, hemisphere, Wigley hull and spar buoy into `out`, naming each file written.
pub fn run(a: &AssetsArgs) -> anyhow::Result<()> {
    for p in crate::geometry::assets::write_all(&a.out)
        .with_context(|| format!("cannot write the meshes into {}", a.out.display()))?
    {
        println!("wrote {}", p.display());
    }
    Ok(())
}
