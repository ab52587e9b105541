//! The OpenFOAM example, end to end: builds (when not yet built) the parcel library and
//! `icoUncoupledWallImpactParcelFoam` against Debian's OpenFOAM v1912, runs the bend case
//! (closed form, table, Weibull; DEM tables with the DEM rebound and the coverage-aware table
//! serial, on 2 and on 4 ranks, also at a 10x time step; a restart, serial and continued on 2
//! ranks; parcels of 2 carriers; carriers of 54-152 um) and checks conservation at every write
//! time against the parcels' `apiLoad` fields, the per-face fields `apiReleased`/`apiDeposited`
//! against the per-patch totals, serial = parallel = restarted to 1e-6, the load chains, and
//! every logged impact recomputed through the library (ctypes) (`openfoam-example/check.py`). Without OpenFOAM it prints SKIP and passes, unless
//! `WALLIMPACT_REQUIRE_OPENFOAM=1` (CI), where a missing OpenFOAM is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

fn on_path(cmd: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {cmd} >/dev/null 2>&1"))
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

#[test]
fn openfoam_bend_case_serial_and_parallel() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let require = std::env::var("WALLIMPACT_REQUIRE_OPENFOAM").is_ok_and(|v| v == "1");
    let source = std::env::var_os("FOAM_SOURCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("openfoam-example/build/openfoam-1912.200626"));

    let mut missing: Vec<String> = ["icoUncoupledKinematicParcelFoam", "mpirun", "g++", "make", "python3"]
        .iter()
        .filter(|c| !on_path(c))
        .map(|c| c.to_string())
        .collect();
    if !source.join("src/OpenFOAM").is_dir() {
        missing.push(format!("OpenFOAM v1912 source tree at {}", source.display()));
    }
    if !missing.is_empty() {
        let msg = format!(
            "missing: {}. Install with `bash .ci/openfoam.sh` (as root: apt-get install openfoam g++ make \
             dpkg-dev python3, then openfoam-example/fetch-openfoam-source.sh)",
            missing.join(", ")
        );
        if require {
            panic!("WALLIMPACT_REQUIRE_OPENFOAM=1 and OpenFOAM is not usable: {msg}");
        }
        // written to the stream itself: the harness captures eprintln! of passing tests
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "SKIP openfoam_bend_case_serial_and_parallel: {msg}");
        return;
    }

    // The libwallimpact.so that cargo built for this test (target/release, beside deps/):
    // Allwmake then links it and leaves cargo alone (a nested `cargo build --lib` relinks
    // the cdylib, ~30 s, when its features differ from the test build's)
    let mut cmd = Command::new("python3");
    cmd.arg(root.join("openfoam-example/check.py")).env("FOAM_SOURCE", &source);
    if let Some(libdir) = std::env::current_exe().ok().and_then(|e| e.parent()?.parent().map(PathBuf::from)) {
        if libdir.join("libwallimpact.so").is_file() {
            cmd.env("WALLIMPACT_LIBDIR", &libdir).env("WALLIMPACT_INCLUDE", root.join("include"));
        }
    }
    let t0 = std::time::Instant::now();
    let status = cmd.status().expect("could not start python3");
    {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "openfoam check.py: {:.1} s", t0.elapsed().as_secs_f64());
    }
    assert!(status.success(), "openfoam-example/check.py failed (logs in openfoam-example/build/runs/*/log.*)");
}
