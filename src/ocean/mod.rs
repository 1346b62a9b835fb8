//! The spectral ocean (docs/waves.md): wave spectra with directional spreading and the finite-depth
//! dispersion (`spectrum`), Tessendorf's periodic FFT tile (`tile`), the sea of several tiles that never
//! repeats (`cascade`) and the linear kinematics of the same
//! waves at any point (`kinematics`), and the far-field mesh of a tile with a hole over the tank
//! (`far_field`). Plain numbers in and out, no files; it may import only `geometry`
//! (docs/architecture.md, "Layers"). docs/waves.md describes the formulas and what is tested.

pub mod cascade;
pub mod far_field;
pub mod kinematics;
pub mod spectrum;
pub mod tile;
pub mod wavemaker;

pub use cascade::{Sea, SeaParams};
pub use kinematics::{Component, Kinematics, Sample};
pub use spectrum::{dispersion, wavenumber, Omnidirectional, Spectrum, Spreading, G};
pub use tile::{Surface, Tile, TileError, TileParams};
