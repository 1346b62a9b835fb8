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
    let cannot = || format!("cannot write the meshes into {}", a.out.display());
    std::fs::create_dir_all(&a.out).with_context(cannot)?;
    for (name, mesh, comment) in crate::geometry::assets::files() {
        let path = a.out.join(name);
        crate::io::mesh::write_obj(&path, &mesh, &comment).with_context(cannot)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
