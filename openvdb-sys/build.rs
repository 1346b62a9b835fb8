//! Builds the C++ shim against the system OpenVDB as a shared object and generates bindings from the shim's
//! C header that load it at run time.
//!
//! OpenVDB ships no pkg-config file on Debian, so the libraries are named here: `openvdb`, `tbb` and `Imath`
//! (the last one is needed when the shim is built without optimisation). `OPENVDB_INCLUDE_DIR` and
//! `OPENVDB_LIB_DIR` point at a non-system install.

use std::env;
use std::path::{Path, PathBuf};

/// The shim's file name, in OUT_DIR and beside the binaries.
const SHIM_FILE: &str = "libhysph_vdb.so";

const INSTALL: &str = "apt-get install libopenvdb-dev libboost-dev libclang-dev";

/// Stops the build with what is missing and the packages to install (no panic backtrace to hide it).
fn fail(what: &str) -> ! {
    eprintln!("\nerror: openvdb-sys: {what}.\nOn Debian or Ubuntu install the build dependencies with:\n\n    {INSTALL}\n\n(or run pipeline/setup.sh as root)\n");
    std::process::exit(1);
}

fn env_dir(name: &str) -> Option<PathBuf> {
    println!("cargo:rerun-if-env-changed={name}");
    env::var_os(name).map(PathBuf::from)
}

fn find_library(extra: Option<&Path>) -> Option<PathBuf> {
    let arch = env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let mut dirs: Vec<PathBuf> = extra.into_iter().map(Path::to_path_buf).collect();
    for d in [
        format!("/usr/lib/{arch}-linux-gnu"),
        "/usr/lib".into(),
        "/usr/lib64".into(),
    ] {
        dirs.push(d.into());
    }
    dirs.push("/usr/local/lib".into());
    dirs.into_iter().find(|d| d.join("libopenvdb.so").exists())
}

fn main() {
    println!("cargo:rerun-if-changed=shim/hysph_vdb.h");
    println!("cargo:rerun-if-changed=shim/hysph_vdb.cpp");

    let include = env_dir("OPENVDB_INCLUDE_DIR");
    let system_include = Path::new("/usr/include");
    let include_dir = include.as_deref().unwrap_or(system_include);
    if !include_dir.join("openvdb/openvdb.h").exists() {
        fail(&format!(
            "the OpenVDB headers were not found ({} is missing)",
            include_dir.join("openvdb/openvdb.h").display()
        ));
    }
    if include.is_none() && !system_include.join("boost/version.hpp").exists() {
        fail(
            "the Boost headers that OpenVDB's headers include were not found (/usr/include/boost)",
        );
    }
    let lib_override = env_dir("OPENVDB_LIB_DIR");
    let lib_dir = match find_library(lib_override.as_deref()) {
        Some(dir) => dir,
        None => fail("the OpenVDB library libopenvdb.so was not found"),
    };

    // The shim is a shared object of its own, loaded at run time (`openvdb_sys::library`), so only the
    // processes that write VDB files pay for OpenVDB: linked into the binary, its start-up alone costs
    // 26 MB of resident memory in every process, the simulation's included.
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    let shim = out.join(SHIM_FILE);
    let mut build = cc::Build::new();
    build
        .cpp(true)
        .std("c++17")
        .pic(true)
        // Debug info would make the object 80 MB (OpenVDB's templates) for no use.
        .debug(false)
        .opt_level(2);
    let mut cmd = build.get_compiler().to_command();
    cmd.args(["-shared", "-Wno-deprecated-declarations", "-Ishim"]);
    if let Some(dir) = &include {
        cmd.arg(format!("-I{}", dir.display()));
    }
    cmd.arg("shim/hysph_vdb.cpp").arg("-o").arg(&shim);
    cmd.arg(format!("-L{}", lib_dir.display()));
    if lib_override.is_some() {
        cmd.arg(format!("-Wl,-rpath,{}", lib_dir.display()));
    }
    // Imath is needed when the shim is built without optimisation.
    cmd.args(["-lopenvdb", "-ltbb", "-lImath"]);
    match cmd.status() {
        Ok(s) if s.success() => {}
        Ok(s) => fail(&format!("compiling the shim against OpenVDB failed ({s})")),
        Err(e) => fail(&format!("the C++ compiler could not be run ({e})")),
    }
    println!("cargo:rustc-env=HVDB_SHIM_PATH={}", shim.display());
    // Beside the binaries too (target/<profile>/), so a copied bin directory finds it.
    if let Some(profile_dir) = out.ancestors().nth(3) {
        let _ = std::fs::copy(&shim, profile_dir.join(SHIM_FILE));
    }

    // bindgen panics (rather than returning an error) when it cannot load libclang.
    let generated = std::panic::catch_unwind(|| {
        bindgen::Builder::default()
            .header("shim/hysph_vdb.h")
            .allowlist_function("hvdb_.*")
            .allowlist_type("hvdb_.*")
            .allowlist_var("HVDB_.*")
            .default_enum_style(bindgen::EnumVariation::Consts)
            .prepend_enum_name(false)
            .dynamic_library_name("Shim")
            .dynamic_link_require_all(true)
            .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()))
            .generate()
    });
    let bindings = match generated {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => {
            eprintln!("error: openvdb-sys: bindgen failed on shim/hysph_vdb.h: {e}");
            std::process::exit(1);
        }
        Err(_) => fail("bindgen could not run libclang"),
    };
    bindings
        .write_to_file(out.join("bindings.rs"))
        .expect("openvdb-sys: cannot write bindings.rs");
}
