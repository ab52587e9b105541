//! What both OpenFOAM tests share: find OpenFOAM and its source tree (SKIP without them, a
//! failure under `WALLIMPACT_REQUIRE_OPENFOAM=1`), then run one of the example's check
//! scripts against the libwallimpact.so cargo built for the test.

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

/// Run `openfoam-example/<script>` for the test `test`; `logs` says where a failure's logs are.
pub fn run_check(test: &str, script: &str, logs: &str) {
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
        let _ = writeln!(std::io::stderr(), "SKIP {test}: {msg}");
        return;
    }

    // The libwallimpact.so that cargo built for this test (target/release, beside deps/):
    // Allwmake then links it and leaves cargo alone (a nested `cargo build --lib` relinks
    // the cdylib, ~30 s, when its features differ from the test build's)
    let mut cmd = Command::new("python3");
    cmd.arg(root.join("openfoam-example").join(script)).env("FOAM_SOURCE", &source);
    if let Some(libdir) = std::env::current_exe().ok().and_then(|e| e.parent()?.parent().map(PathBuf::from)) {
        if libdir.join("libwallimpact.so").is_file() {
            cmd.env("WALLIMPACT_LIBDIR", &libdir).env("WALLIMPACT_INCLUDE", root.join("include"));
        }
    }
    let t0 = std::time::Instant::now();
    let status = cmd.status().expect("could not start python3");
    {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "openfoam {script}: {:.1} s", t0.elapsed().as_secs_f64());
    }
    assert!(status.success(), "openfoam-example/{script} failed (logs in {logs})");
}
