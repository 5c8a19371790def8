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
fn toon_sheets_carry_the_response_and_its_transfer_curve() {
    // Toon has no f_r: the numbers are what one white light adds. Brass
    // under the default toon (one threshold at 0.5): seen along the normal,
    // k_d below 60 degrees of incidence, 0 from there on, plus the banded
    // highlight (N.H)^27.8974 >= 0.5 only within 15.2 degrees of the
    // normal (N.H = cos(a / 2) >= 0.5^(1 / 27.8974)), k_s there. The lit
    // test is the renderer's f32 one: cos 60 degrees rounds either side of 0.5.
    let prefix = temp("toon");
    let out = glint(&["brdf", "brass", "--model", "toon", "--size", "64", "--json", "--npy", prefix.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["quantity"], "response");
    assert!(v.get("albedo").is_none());
    let (kd, ks) = ([0.780392f64, 0.568627, 0.113725], [0.992157f64, 0.941176, 0.807843]);
    let transfer = v["transfer"].as_array().unwrap();
    assert_eq!(transfer.len(), 181);
    for row in transfer {
        let a = row["angle_deg"].as_f64().unwrap();
        let lit = (a as f32).to_radians().cos() >= 0.5;
        let highlight = (a / 2.0).to_radians().cos().powf(27.8974) >= 0.5;
        for k in 0..3 {
            let want = if lit { kd[k] } else { 0.0 } + if highlight { ks[k] } else { 0.0 };
            let got = row["value"][k].as_f64().unwrap();
            assert!((got - want).abs() < 1e-5, "{row}");
        }
    }
    let curve = std::fs::read(prefix.with_extension("transfer.npy")).unwrap();
    assert!(String::from_utf8_lossy(&curve[10..80]).contains("'shape': (181, 4)"));
    let out = glint(&["brdf", "brass", "--model", "gooch", "--size", "64", "-o", temp("gooch.png").to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn bad_requests_are_one_line_and_exit_2() {
    let out_png = temp("never.png");
    let out_png = out_png.to_str().unwrap();
    for (args, expect) in [
        (vec!["brdf", "brass", "--light", "95", "-o", out_png], "[0, 90)"),
        (vec!["brdf", "brass", "--light", "a,b", "-o", out_png], "--light"),
        (vec!["brdf", "no such thing", "-o", out_png], "neither a preset"),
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
