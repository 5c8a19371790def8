//! `glint brdf`: the sheet, its numbers, and its refusals.

use std::path::PathBuf;
use std::process::{Command, Output};

fn glint(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glint")).args(args).output().expect("glint runs")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-brdf-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_sheet_is_a_png_twice_the_panel_square() {
    let path = temp("sheet.png");
    let out = glint(&["brdf", "brass", "--light", "30,20", "--size", "96", "-o", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = std::fs::read(&path).unwrap();
    // PNG signature, then IHDR's width and height (big-endian).
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 192);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 192);
}

#[test]
fn the_numbers_of_lambert_are_k_d_over_pi_and_k_d() {
    // Any preset under --model lambert: f_r = k_d / pi in every direction,
    // and its directional albedo is k_d (brass: k_d = 0.780392, 0.568627,
    // 0.113725, SGI's table).
    let out = glint(&["brdf", "brass", "--model", "lambert", "--light", "60", "--size", "64", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"], "lambert");
    let kd = [0.780392f64, 0.568627, 0.113725];
    let polar = v["polar"].as_array().unwrap();
    assert_eq!(polar.len(), 361);
    let mid = &polar[180]["value"];
    for k in 0..3 {
        let f = mid[k].as_f64().unwrap();
        assert!((f - kd[k] / std::f64::consts::PI).abs() < 1e-6, "channel {k}: {f}");
    }
    for row in v["albedo"].as_array().unwrap() {
        for k in 0..3 {
            let a = row["value"][k].as_f64().unwrap();
            assert!((a - kd[k]).abs() < 1e-4, "{row}");
        }
    }
}

#[test]
fn npy_tables_have_four_columns() {
    let prefix = temp("numbers");
    let out = glint(&["brdf", "chrome", "--size", "64", "--npy", prefix.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let polar = std::fs::read(prefix.with_extension("polar.npy")).unwrap();
    let header = String::from_utf8_lossy(&polar[10..80]);
    assert!(header.contains("'shape': (361, 4)"), "{header}");
    let albedo = std::fs::read(prefix.with_extension("albedo.npy")).unwrap();
    assert!(String::from_utf8_lossy(&albedo[10..80]).contains("'shape': (90, 4)"));
}

#[test]
fn bad_requests_are_one_line_and_exit_2() {
    let out_png = temp("never.png");
    let out_png = out_png.to_str().unwrap();
    for (args, expect) in [
        (vec!["brdf", "brass", "--light", "95", "-o", out_png], "[0, 90)"),
        (vec!["brdf", "brass", "--light", "a,b", "-o", out_png], "--light"),
        (vec!["brdf", "no such thing", "-o", out_png], "neither a preset"),
        (vec!["brdf", "brass", "--model", "gooch", "-o", out_png], "not a reflectance function"),
        (vec!["brdf", "brass"], "nothing to write"),
    ] {
        let out = glint(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = stderr(&out);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
    assert!(!std::path::Path::new(out_png).exists());
}
