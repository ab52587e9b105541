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
    let out = Command::new(&exe).output().expect("run readme_example");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    // 10 m/s at 36.9°: the closed form gives 0.930 (between 0.92 at 30° and 0.94 at 45°);
    // the carrier keeps 0.070 of its load, then 0.070² = 0.0049 after the second hit.
    let first = "speed 10.0 m/s, angle 36.9 deg: 0.930 of the API detaches (0.000 to the wall), 0.070 of the load left";
    let second =
        "speed 10.0 m/s, angle 36.9 deg: 0.930 of the API detaches (0.000 to the wall), 0.005 of the load left";
    assert!(text.contains(first) && text.contains(second), "{text}");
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
