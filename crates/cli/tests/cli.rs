//! The `tacstyle` binary end to end: generate, inspect, and refuse bad input without panicking.

use std::process::Command;

fn tacstyle() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tacstyle"))
}

#[test]
fn demos_then_inspect_json() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("wipe.toml");
    std::fs::write(&cfg, "[demo]\nheights = [0.05, 0.15]\n\n[scene]\nsettle_steps = 300\n").unwrap();
    let out = tmp.path().join("ds");
    let run = tacstyle()
        .args(["demos", "wipe", "--per-style", "1", "--seed", "9", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("2 episodes"), "{text}");

    let run = tacstyle().arg("inspect").arg(&out).arg("--json").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["task"], "wipe");
    assert_eq!(v["total_episodes"], 2);
    let styles = v["styles"].as_array().unwrap();
    assert_eq!(styles[0]["style_value"], 0.05);
    let firm = styles[0]["mean_tactile_normal_sweep"].as_f64().unwrap();
    let light = styles[1]["mean_tactile_normal_sweep"].as_f64().unwrap();
    assert!(firm > light + 0.05, "firm {firm} vs light {light}");

    // A second write to the same folder is refused unless asked for.
    let again = tacstyle()
        .args(["demos", "wipe", "--per-style", "1", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
}

#[test]
fn bad_inputs_give_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tacstyle().arg("inspect").arg(tmp.path().join("nothing")).output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("meta/info.json") && !err.contains("panicked"), "{err}");

    let cfg = tmp.path().join("bad.toml");
    std::fs::write(&cfg, "[scene]\ncloth_mas = 1.0\n").unwrap();
    let run = tacstyle()
        .args(["demos", "wipe", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(tmp.path().join("o"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("cloth_mas") && !err.contains("panicked"), "{err}");
}
