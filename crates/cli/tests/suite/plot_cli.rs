//! `cefas plot`: every kind writes a valid SVG with axes and data, and a PNG copy; bad inputs exit with code 2.

use std::path::Path;

use crate::cefas_command as cefas;

/// Total number of points in the `<polyline>`s of an SVG (dashed lines are many short polylines).
fn polyline_points(svg: &str) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|s| s.split("points=\"").nth(1))
        .map(|s| s.split('"').next().unwrap_or("").split_whitespace().count())
        .sum()
}

fn check_svg(path: &Path, must_have: &[&str], min_points: usize) {
    let svg = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(svg.contains("<svg"), "{}: not an SVG", path.display());
    assert!(svg.trim_end().ends_with("</svg>"), "{}: truncated SVG", path.display());
    assert!(
        svg.matches("<text").count() >= 8,
        "{}: too few text labels",
        path.display()
    );
    for s in must_have {
        assert!(svg.contains(s), "{}: missing {s:?}", path.display());
    }
    let n = polyline_points(&svg);
    assert!(
        n >= min_points,
        "{}: polylines have {n} points, expected >= {min_points}",
        path.display()
    );
    let png = path.with_extension("png");
    let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{}: not a PNG", png.display());
}

const TF71: &str =
    r#"{"tf": {"num": [1625, -1295], "den": [1, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]}, "ts": null}"#;

#[test]
fn every_kind_draws_axes_and_data() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("tf71.json");
    std::fs::write(&model, TF71).unwrap();
    let cases: [(&str, &[&str], usize); 6] = [
        ("step", &["time (s)", "output", "tf71"], 200),
        ("impulse", &["time (s)", "output"], 200),
        ("bode", &["frequency (rad/s)", "magnitude (dB)", "phase (deg)"], 200),
        ("nyquist", &["real axis", "imaginary axis", "critical point"], 200),
        ("rlocus", &["real axis (1/s)", "open-loop poles", "open-loop zeros"], 20),
        ("pzmap", &["real axis (1/s)", "poles", "zeros"], 0),
    ];
    for (kind, labels, pts) in cases {
        let out = dir.path().join(format!("{kind}.svg"));
        let o = cefas()
            .args(["plot", kind])
            .arg(&model)
            .arg("--out")
            .arg(&out)
            .arg("--json")
            .output()
            .unwrap();
        assert!(o.status.success(), "{kind}: {}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["svg"].as_str().unwrap(), out.display().to_string());
        check_svg(&out, labels, pts);
    }
}

#[test]
fn discrete_pzmap_has_unit_circle() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("d.json");
    std::fs::write(
        &model,
        r#"{"tf": {"num": [0.1, 0.05], "den": [1, -1.2, 0.5]}, "ts": 0.1}"#,
    )
    .unwrap();
    let out = dir.path().join("pz.svg");
    let o = cefas()
        .args(["plot", "pzmap"])
        .arg(&model)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_svg(&out, &["unit circle"], 150);
}

#[test]
fn bad_inputs_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"tf": {"num": [1], "dem": [1, 2]}}"#).unwrap();
    let o = cefas()
        .args(["plot", "step"])
        .arg(&bad)
        .args(["--out", "x.svg"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("dem"));

    let model = dir.path().join("m.json");
    std::fs::write(&model, TF71).unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, "t_final = 10\ncolour = \"red\"\n").unwrap();
    let o = cefas()
        .args(["plot", "step"])
        .arg(&model)
        .arg("--out")
        .arg(dir.path().join("s.svg"))
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("colour"));

    let o = cefas()
        .args(["plot", "step"])
        .arg(&model)
        .arg("--out")
        .arg(dir.path().join("s.svg"))
        .arg("--t-final=-3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("t_final"));
}
