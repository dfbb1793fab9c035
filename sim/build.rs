//! Build script: only with the `sumo` feature, adds an rpath to the
//! libpython pyo3 links against, so the binary loads that interpreter's
//! shared library at run time instead of whatever the system has first on
//! its library path (STACK-NOTES: "linking trap"). Without the feature it
//! does nothing.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    #[cfg(feature = "sumo")]
    pyo3_build_config::add_libpython_rpath_link_args();
}
