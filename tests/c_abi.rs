//! Builds tests/c/abi_test.c with the system C compiler against the cdylib that cargo built
//! for this test run, and runs it. With `WALLIMPACT_VALGRIND=1` the program runs under
//! valgrind's memcheck (no leak, no invalid access allowed). With `WALLIMPACT_LEAN_LIB=1` the
//! library is the C-ABI-only build (`--no-default-features`), as the README builds it.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder holding libwallimpact.so for this profile (target/<profile>).
fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap().to_path_buf(); // target/<profile>/deps/..
                                                                     // `cargo test` builds the rlib only; (re)build the cdylib of this profile so that the C
                                                                     // program links the code under test, never a stale library.
    let release = dir.file_name().map(|n| n == "release").unwrap_or(false);
    let mut c = Command::new(env!("CARGO"));
    c.args(["build", "--lib"]).current_dir(env!("CARGO_MANIFEST_DIR"));
    if release {
        c.arg("--release");
    }
    // WALLIMPACT_LEAN_LIB=1: test the library-only build the README gives to C users. A test
    // run without the generator (`--no-default-features`) builds that one too: the full
    // cdylib would need what the lean run must not (fontconfig headers) and minutes to build.
    if std::env::var_os("WALLIMPACT_LEAN_LIB").is_some() || cfg!(not(feature = "generator")) {
        c.arg("--no-default-features");
    }
    assert!(c.status().unwrap().success(), "cargo build --lib failed");
    assert!(dir.join("libwallimpact.so").exists(), "no libwallimpact.so in {}", dir.display());
    dir
}

fn build_c(src: &Path, out: &Path, lib: &Path) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let status = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
        .args(["-std=c11", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-pthread"])
        .arg("-I")
        .arg(root.join("include"))
        .arg(src)
        .arg("-o")
        .arg(out)
        .arg("-L")
        .arg(lib)
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lwallimpact", "-lm"])
        .status()
        .expect("a C compiler (cc) is needed for the C-ABI test");
    assert!(status.success(), "compiling {} failed", src.display());
}

#[test]
fn c_abi_program_passes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = lib_dir();
    let exe = lib.join("abi_test");
    build_c(&root.join("tests/c/abi_test.c"), &exe, &lib);
    let mut cmd = if std::env::var_os("WALLIMPACT_VALGRIND").is_some() {
        let mut c = Command::new("valgrind");
        c.args(["--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite,indirect", "-q"])
            .arg(&exe);
        c
    } else {
        Command::new(&exe)
    };
    cmd.arg(root.join("tests/data/tables"));
    let out = cmd.output().expect("run abi_test");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    println!("{text}");
    assert!(out.status.success(), "abi_test failed ({:?}):\n{text}", out.status);
    assert!(text.contains("all checks passed"));
}

#[test]
fn readme_c_example_compiles_and_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = lib_dir();
    let exe = lib.join("readme_example");
    build_c(&root.join("tests/c/readme_example.c"), &exe, &lib);
    // From the repository's root, as a user runs it (the table's path is relative).
    let out = Command::new(&exe).current_dir(root).output().expect("run readme_example");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    // What the program must print: the same two calls made here through the library's ABI
    // (the default table, 10 m/s at 36.9°, w_y = 2e4 rad/s; the second call with the load the
    // first left, answered by the full-load table and flagged, which the program accepts).
    let mut expected = Vec::new();
    unsafe {
        use std::ffi::CString;
        use wallimpact::ffi;
        let path = CString::new(root.join("tables/table1-elastic.json").to_str().unwrap()).unwrap();
        let m = ffi::wi_model_from_table(path.as_ptr());
        assert!(!m.is_null());
        let (v, omega, n) = ([8.0, 0.0, -6.0], [0.0, 2e4, 0.0], [0.0, 0.0, 1.0]);
        let (mut remaining, mut history) = (1.0, 0.0);
        for _ in 0..2 {
            let mut imp = ffi::WiImpact::default();
            assert!(ffi::wi_impact_frame(v.as_ptr(), omega.as_ptr(), n.as_ptr(), &mut imp) <= ffi::WI_CLAMPED);
            let q = ffi::WiQuery {
                speed_m_s: imp.speed_m_s,
                angle_rad: imp.angle_rad,
                spin_y_rad_s: imp.spin_y_rad_s,
                remaining,
                carrier_diameter_m: 0.0,
                history,
            };
            let mut r = ffi::WiResult::default();
            assert!(ffi::wi_evaluate(m, &q, &mut r) <= ffi::WI_CLAMPED);
            expected.push(format!(
                "speed {:.1} m/s, angle {:.1} deg: {:.3} of the API detaches ({:.3} to the wall), {:.3} of the load left",
                imp.speed_m_s,
                imp.angle_rad * 57.29577951308232,
                r.fraction,
                r.deposited,
                r.remaining_after
            ));
            remaining = r.remaining_after;
            history = r.history_after;
        }
        ffi::wi_model_free(m);
    }
    assert!(expected[0].starts_with("speed 10.0 m/s, angle 36.9 deg"), "{expected:?}");
    assert_eq!(text.lines().collect::<Vec<_>>(), expected, "{text}");
}

/// The README's C example is tests/c/readme_example.c, less its first (comment) line.
#[test]
fn readme_c_example_is_the_tested_program() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let program = std::fs::read_to_string(root.join("tests/c/readme_example.c")).unwrap();
    let body = program.split_once('\n').unwrap().1;
    let section = &readme[readme.find("## Using wallimpact from any C/C++ tracker").expect("the README's C section")..];
    let start = section.find("```c\n").expect("a C block") + 5;
    let block = &section[start..start + section[start..].find("```\n").unwrap()];
    assert_eq!(block, body, "README.md's C example and tests/c/readme_example.c differ");
}
