//! The code_saturne example, end to end: `code_saturne-example/check.py` runs the bend case
//! with code_saturne 6.0's Lagrangian module (its user sources compiled by `code_saturne run`
//! against libwallimpact) with its committed settings (the default DEM tables), a restart at
//! 0.01 s, the DEM tables with the DEM rebound and the history table, and with the closed form
//! and no drag and no gravity; it checks the injection,
//! conservation at every step, the load chain of every carrier, every logged impact recomputed
//! through the C ABI (ctypes, max difference 0), restart = uninterrupted run, and the
//! ballistic run against `ballistic.py` impact by impact and, when `openfoam-example` is built
//! (CI builds it first), against the OpenFOAM adapter on the same carriers. Without
//! code_saturne it prints SKIP and passes, unless `WALLIMPACT_REQUIRE_CODE_SATURNE=1` (CI),
//! where a missing code_saturne is a failure.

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
fn code_saturne_bend_case() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let require = std::env::var("WALLIMPACT_REQUIRE_CODE_SATURNE").is_ok_and(|v| v == "1");

    // code_saturne compiles the case's C and Fortran user sources itself at every run
    let missing: Vec<&str> =
        ["code_saturne", "gcc", "gfortran", "python3"].into_iter().filter(|c| !on_path(c)).collect();
    if !missing.is_empty() {
        let msg = format!(
            "missing: {}. Install with `bash .ci/code_saturne.sh` (as root: apt-get install \
             --no-install-recommends code-saturne libcurl4-openssl-dev gfortran python3)",
            missing.join(", ")
        );
        if require {
            panic!("WALLIMPACT_REQUIRE_CODE_SATURNE=1 and code_saturne is not usable: {msg}");
        }
        // written to the stream itself: the harness captures eprintln! of passing tests
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "SKIP code_saturne_bend_case: {msg}");
        return;
    }

    // The libwallimpact.so that cargo built for this test (target/release, beside deps/):
    // the case links it and the check loads it, so both use the library under test
    let mut cmd = Command::new("python3");
    cmd.arg(root.join("code_saturne-example/check.py"));
    if let Some(libdir) = std::env::current_exe().ok().and_then(|e| e.parent()?.parent().map(PathBuf::from)) {
        if libdir.join("libwallimpact.so").is_file() {
            cmd.env("WALLIMPACT_LIBDIR", &libdir);
        }
    }
    let t0 = std::time::Instant::now();
    let status = cmd.status().expect("could not start python3");
    {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "code_saturne check.py: {:.1} s", t0.elapsed().as_secs_f64());
    }
    assert!(
        status.success(),
        "code_saturne-example/check.py failed (logs in code_saturne-example/build/runs/*/RESU/*/)"
    );
}
