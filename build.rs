//! The shipped scenarios, URDF and meshes are built into the binary (`src/cli/defaults.rs`);
//! rebuild when they change.
fn main() {
    for dir in ["scenarios", "urdf", "assets"] {
        println!("cargo:rerun-if-changed={dir}");
    }
}
