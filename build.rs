// Generates the C++ side of the bridge (header + glue). The glue and the cxx runtime end up
// inside target/<profile>/libdem.a, so the OpenFOAM side only needs the header folder
// target/cxxbridge and the archive.
fn main() {
    cxx_build::bridge("src/bridge.rs")
        .std("c++11")
        .compile("dem-bridge");
    println!("cargo:rerun-if-changed=src/bridge.rs");
}
