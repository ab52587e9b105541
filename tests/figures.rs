//! `make_figures` writes every figure as non-empty PNG and SVG files.
//!
//! The quick test uses the SYNTHETIC fixture table (a formula, not DEM data) under the three
//! shipped names, unless `WALLIMPACT_FIGURE_TABLES` names a directory with the real tables.
//! The ignored test regenerates `docs/figures/` from `tables/` (what
//! `wallimpact-dem plot --tables tables --out docs/figures` does):
//! `cargo test --test figures -- --ignored`.

use std::path::{Path, PathBuf};
use wallimpact::report::figures::{make_figures, FigureOptions, FIGURE_NAMES};

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wallimpact-figures-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fixture_tables(dir: &Path) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tables/synthetic-small.json");
    for name in ["table1-elastic.json", "table1-sticky.json", "tong2015-elastic.json"] {
        std::fs::copy(&src, dir.join(name)).unwrap();
    }
    // The sized tables of the η-against-diameter figure: synthetic, on the fixture's axes.
    let t = wallimpact::model::table::Table::load(&src).unwrap();
    let axes =
        wallimpact::model::table::Axes::new(t.speed_m_s().to_vec(), t.angle_rad().to_vec(), t.spin_y_rad_s().to_vec());
    let sized = wallimpact::model::table::synthetic::synthetic_sized_table(axes, &[50e-6, 100e-6, 200e-6]);
    for name in ["table1-elastic-sizes.json", "table1-sticky-sizes.json"] {
        sized.write_json(dir.join(name)).unwrap();
    }
}

#[test]
fn quick_figures_are_written_as_png_and_svg() {
    let root = scratch("quick");
    let tables = match std::env::var_os("WALLIMPACT_FIGURE_TABLES") {
        Some(d) => PathBuf::from(d),
        None => {
            let t = root.join("tables");
            std::fs::create_dir_all(&t).unwrap();
            fixture_tables(&t);
            t
        }
    };
    let out = root.join("out");
    let opts = FigureOptions { tables_dir: tables, out_dir: out.clone(), only: None, quick: true };
    let mut log = Vec::new();
    let files = make_figures(&opts, &mut |s: &str| log.push(s.to_string())).unwrap();
    let real = std::env::var_os("WALLIMPACT_FIGURE_TABLES").is_some();
    if !real {
        assert_eq!(files.len(), 2 * FIGURE_NAMES.len(), "{files:?}");
    }
    for name in FIGURE_NAMES {
        if real && !files.contains(&out.join(format!("{name}.png"))) {
            assert!(log.iter().any(|l| l.contains(name) && l.contains("skipped")), "{name} neither drawn nor skipped");
            continue;
        }
        for ext in ["png", "svg"] {
            let p = out.join(format!("{name}.{ext}"));
            assert!(files.contains(&p), "{} not reported", p.display());
            let bytes = std::fs::read(&p).unwrap();
            assert!(bytes.len() > 1000, "{} is {} bytes", p.display(), bytes.len());
            if ext == "png" {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} is not a PNG", p.display());
            } else {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg"), "{} is not an SVG", p.display());
            }
        }
    }
    // The synthetic fixture is labelled as such in the figures drawn from it.
    if std::env::var_os("WALLIMPACT_FIGURE_TABLES").is_none() {
        let svg = std::fs::read_to_string(out.join("fig03-eta-vs-angle.svg")).unwrap();
        assert!(svg.contains("SYNTHETIC"), "synthetic source not labelled");
    }
    assert!(!log.is_empty());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn only_selects_and_unknown_names_are_refused() {
    let root = scratch("only");
    let t = root.join("tables");
    std::fs::create_dir_all(&t).unwrap();
    fixture_tables(&t);
    let mut opts = FigureOptions {
        tables_dir: t.clone(),
        out_dir: root.join("out"),
        only: Some(vec!["fig03-eta-vs-angle".into()]),
        quick: true,
    };
    let files = make_figures(&opts, &mut |_| {}).unwrap();
    assert_eq!(files.len(), 2);
    opts.only = Some(vec!["fig99".into()]);
    let e = make_figures(&opts, &mut |_| {}).unwrap_err().to_string();
    assert!(e.contains("fig99") && e.contains("fig03-eta-vs-angle"), "{e}");
    // A missing table is an error naming the file when the figure is asked for by name, and
    // skips that figure otherwise.
    std::fs::remove_file(t.join("table1-sticky.json")).unwrap();
    opts.only = Some(vec!["fig07-elastic-vs-sticky".into()]);
    let e = make_figures(&opts, &mut |_| {}).unwrap_err().to_string();
    assert!(e.contains("table1-sticky.json"), "{e}");
    opts.only = None;
    opts.out_dir = root.join("out2");
    let mut log = Vec::new();
    let files = make_figures(&opts, &mut |s: &str| log.push(s.to_string())).unwrap();
    assert!(!files.iter().any(|f| f.to_string_lossy().contains("fig07")), "{files:?}");
    assert!(files.iter().any(|f| f.to_string_lossy().contains("fig03")), "{files:?}");
    assert!(
        log.iter().any(|l| l.contains("fig07") && l.contains("skipped") && l.contains("table1-sticky.json")),
        "{log:?}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// Regenerates the committed figures: tables from `WALLIMPACT_FIGURE_TABLES` (default
/// `tables`), output `WALLIMPACT_FIGURE_OUT` (default `docs/figures`).
#[test]
#[ignore]
fn regenerate_docs_figures() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tables = std::env::var_os("WALLIMPACT_FIGURE_TABLES").map_or_else(|| root.join("tables"), PathBuf::from);
    let out = std::env::var_os("WALLIMPACT_FIGURE_OUT").map_or_else(|| root.join("docs/figures"), PathBuf::from);
    let only = std::env::var("WALLIMPACT_FIGURE_ONLY").ok().map(|s| s.split(',').map(String::from).collect());
    let quick = std::env::var_os("WALLIMPACT_FIGURE_QUICK").is_some();
    let opts = FigureOptions { tables_dir: tables, out_dir: out, only, quick };
    let files = make_figures(&opts, &mut |s: &str| eprintln!("{s}")).unwrap();
    eprintln!("{} files", files.len());
}
