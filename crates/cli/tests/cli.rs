//! The `tacstyle` binary end to end: generate, inspect, and refuse bad input without panicking.

use std::process::Command;

fn tacstyle() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tacstyle"))
}

/// `tacstyle chat ARGS --session LOG` with `prompts` on its standard input (one per line); its
/// output once it has read them all.
fn chat_with(args: &[&std::ffi::OsStr], session: &std::path::Path, prompts: &str) -> std::process::Output {
    use std::io::Write;
    let mut child = tacstyle()
        .arg("chat")
        .args(args)
        .arg("--session")
        .arg(session)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(prompts.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

/// `tacstyle serve` of `ck` on a free loopback port (its log on a pipe); the process and its
/// `ws://` address, read from the line it prints when it listens.
fn serve_checkpoint(ck: &std::path::Path) -> (std::process::Child, String) {
    use std::io::BufRead;
    let mut server = tacstyle()
        .args(["serve", "--port", "0", "--checkpoint"])
        .arg(ck)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(server.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let url = line.split_whitespace().find(|w| w.starts_with("ws://")).unwrap().to_string();
    (server, url)
}

#[test]
fn demos_then_inspect_json() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("wipe.toml");
    std::fs::write(&cfg, "[demo]\nheights = [0.05, 0.15]\n\n[scene]\nsettle_steps = 300\n").unwrap();
    let out = tmp.path().join("ds");
    let run = demos("wipe", &cfg, &out, &["--per-style", "1", "--seed", "9"]);
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("2 episodes"), "{text}");

    let run = tacstyle().arg("inspect").arg(&out).arg("--json").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["task"], "wipe");
    assert_eq!(v["total_episodes"], 2);
    let styles = v["styles"].as_array().unwrap();
    assert_eq!(styles[0]["style_value"], 0.05);
    let firm = styles[0]["tactile_summary"].as_f64().unwrap();
    let light = styles[1]["tactile_summary"].as_f64().unwrap();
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
    assert!(styles.iter().all(|s| s["task"] == "wipe the table with the cloth"), "{v}");
}

/// `demos --task-text style`: each style's episodes carry its preference label as their task
/// sentence (what a lerobot language-conditioned policy reads), the task's sentence with the
/// style's values where the built-in labels have none; training reads them as styles.
#[test]
fn demos_can_write_each_styles_label_as_its_task_sentence() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("wipe.toml");
    std::fs::write(&cfg, "[demo]\nheights = [0.05, 0.09, 0.15]\n\n[scene]\nsettle_steps = 300\n").unwrap();
    let out = tmp.path().join("ds");
    let run = demos("wipe", &cfg, &out, &["--per-style", "1", "--task-text", "style"]);
    assert!(String::from_utf8_lossy(&run.stdout).contains("task sentences:"));
    let ds = data::Dataset::read(&out).unwrap();
    let labels = reason::Labels::builtin();
    let tasks: Vec<&str> = ds.episodes.iter().map(|e| e.task.as_str()).collect();
    assert_eq!(
        tasks,
        [
            labels.first_for_style("wipe", 0.05, 1e-6).unwrap(),
            "wipe the table with the cloth (height 0.090 m)",
            labels.first_for_style("wipe", 0.15, 1e-6).unwrap(),
        ]
    );
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("meta/info.json")).unwrap()).unwrap();
    assert_eq!(info["total_tasks"], 3);
    // Trained with the task sentences as the styles: the two ends are the extreme labels.
    let ck = tmp.path().join("ck");
    let run = tacstyle()
        .args(["train", "--style-from", "task", "--task", "wipe", "--epochs", "2", "--sweep-points", "0", "--data"])
        .arg(&out)
        .arg("--out")
        .arg(&ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let latents: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ck.join("latents.json")).unwrap()).unwrap();
    let ends = [latents["z_min_label"].as_str().unwrap_or(""), latents["z_max_label"].as_str().unwrap_or("")];
    assert!(ends.contains(&tasks[0]) && ends.contains(&tasks[2]), "{latents}");

    // `annotation`: the style's labels in turn, one per demonstration (two of the firmest style).
    let out = tmp.path().join("annotated");
    std::fs::write(&cfg, "[demo]\nheights = [0.05]\n\n[scene]\nsettle_steps = 300\n").unwrap();
    let run = demos("wipe", &cfg, &out, &["--per-style", "2", "--task-text", "annotation"]);
    assert!(String::from_utf8_lossy(&run.stdout).contains("(and 1 other sentence)"));
    let ds = data::Dataset::read(&out).unwrap();
    let tasks: Vec<&str> = ds.episodes.iter().map(|e| e.task.as_str()).collect();
    assert_eq!(tasks, labels.for_style("wipe", 0.05, 1e-6)[..2]);
}

#[test]
fn demos_over_height_and_speed_from_the_shipped_config() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/wipe-height-speed.toml");
    let out = tmp.path().join("ds");
    let run = demos("wipe", &cfg, &out, &["--per-style", "1", "--seed", "2"]);
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("9 episodes") && text.contains("style axes: height (m), speed (m/s)"), "{text}");

    let run = tacstyle().arg("inspect").arg(&out).arg("--json").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let styles = v["styles"].as_array().unwrap();
    assert_eq!(styles.len(), 9, "one row per (height, speed) cell");
    for s in styles {
        let axes = s["axes"].as_array().unwrap();
        assert_eq!(axes[0]["value"], s["style_value"]);
        for a in axes {
            let (asked, got) = (a["value"].as_f64().unwrap(), a["mean_measured"].as_f64().unwrap());
            // The demonstrator's noise: ± 0.01 on either axis.
            assert!((got - asked).abs() < 0.015, "{}: asked {asked}, measured {got}", a["name"]);
        }
    }
}

/// The product path of a latent over two named styles: demonstrations over height × speed, a
/// two-dimensional training with a sweep per axis, `ask` with composite and relative prompts, and
/// the composite evaluation.
#[test]
fn a_two_style_checkpoint_answers_composite_prompts_one_axis_at_a_time() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("grid.toml");
    std::fs::write(&cfg, "[demo]\nheights = [0.05, 0.15]\nspeeds = [0.05, 0.15]\nper_style = 2\n").unwrap();
    let data = tmp.path().join("ds");
    demos("wipe", &cfg, &data, &["--seed", "3"]);
    let ckpt = tmp.path().join("ckpt");
    let run = tacstyle()
        .args(["train", "--epochs", "5", "--sweep-points", "3", "--no-sweep-check", "--data"])
        .arg(&data)
        .arg("--out")
        .arg(&ckpt)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("axis height (z[0])") && text.contains("axis speed (z[1])"), "{text}");
    let latents: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ckpt.join("latents.json")).unwrap()).unwrap();
    let axes = latents["axes"].as_array().unwrap();
    assert_eq!(axes.len(), 2);
    for (a, name) in axes.iter().zip(["height", "speed"]) {
        assert_eq!(a["name"], name);
        assert!(a["calibration"]["z"].as_array().is_some_and(|z| z.len() >= 3), "{a}");
        let sweep: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(ckpt.join(format!("sweep-{name}.json"))).unwrap()).unwrap();
        assert_eq!(sweep["axis"], name);
        assert_eq!(sweep["points"][0]["axis_styles"].as_array().map(Vec::len), Some(2), "{sweep}");
    }

    let ask = |prompt: &str, z_prev: Option<&str>| -> serde_json::Value {
        let mut cmd = tacstyle();
        cmd.args(["ask", "--json", "--checkpoint"]).arg(&ckpt).args(["--prompt", prompt]);
        if let Some(z) = z_prev {
            cmd.args(["--z-prev", z]);
        }
        let run = cmd.output().unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        serde_json::from_slice(&run.stdout).unwrap()
    };
    // The low and high end of each axis, as the labels say.
    let low_end = |a: &serde_json::Value| -> f64 {
        let lo = a["label_min"].as_str().unwrap().starts_with("low ");
        let (zmin, zmax) = (a["z_min"].as_f64().unwrap(), a["z_max"].as_f64().unwrap());
        if lo {
            zmin
        } else {
            zmax
        }
    };
    let v = ask("wipe firmly but slowly", None);
    for a in v["axes"].as_array().unwrap() {
        // firm = the lowest height; slow = the lowest speed
        let (z, low) = (a["z"].as_f64().unwrap(), low_end(a));
        let width = (a["z_max"].as_f64().unwrap() - a["z_min"].as_f64().unwrap()).abs();
        assert!((z - low).abs() < 0.4 * width, "{}: z {z}, low end {low}: {v}", a["name"]);
        assert_eq!(a["kind"], "absolute");
    }
    let start = v["z"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>();
    let prev = format!("{},{}", start[0], start[1]);
    let v = ask("a bit faster, same pressure", Some(&prev));
    let axes = v["axes"].as_array().unwrap();
    assert_eq!(axes[0]["z"].as_f64().unwrap(), start[0], "the height stays: {v}");
    let (z1, low1) = (axes[1]["z"].as_f64().unwrap(), low_end(&axes[1]));
    assert!((z1 - low1).abs() > (start[1] - low1).abs(), "faster moves away from the slow end: {v}");
    let bad = tacstyle()
        .args(["ask", "--checkpoint"])
        .arg(&ckpt)
        .args(["--prompt", "faster", "--z-prev", "0.1"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("2 style axes"), "{}", String::from_utf8_lossy(&bad.stderr));

    // `chat`: one decision per axis, a rollout, each axis's achieved style; the second prompt
    // names the speed only, so the height's z stays.
    let session = tmp.path().join("chat2d.jsonl");
    let ck_arg = ["--checkpoint".as_ref(), ckpt.as_os_str()];
    let out = chat_with(&ck_arg, &session, "wipe firmly but slowly\nmuch faster, same pressure\n");
    let (text, err) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{err}");
    assert!(err.contains("height: z in [") && err.contains("speed: z in ["), "the header names both axes: {err}");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(lines.iter().all(|l| l.contains("achieved height ") && l.contains(" m/s")), "{text}");
    let turns: Vec<serde_json::Value> =
        std::fs::read_to_string(&session).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(turns.len(), 2);
    let z = |t: &serde_json::Value| -> Vec<f64> {
        t["z"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
    };
    let (first, second) = (z(&turns[0]), z(&turns[1]));
    assert_eq!(first.len(), 2);
    assert_eq!(second[0], first[0], "the height stays where the speed alone was asked to move");
    assert_ne!(second[1], first[1]);
    assert_eq!(turns[1]["z_before"], turns[0]["z"]);
    for t in &turns {
        let a = &t["achieved_axes"];
        assert!(a["height"].is_number() && a["speed"].is_number(), "{t}");
    }
    // `rollout` at the first turn's z and seed reports each axis's z, range and achieved style,
    // the chat's; a z of one value is refused in words.
    let z0 = format!("{},{}", first[0], first[1]);
    let seed = turns[0]["seed"].as_u64().unwrap().to_string();
    let run = tacstyle()
        .args(["rollout", "--json", "--seed", &seed, "--z", &z0, "--checkpoint"])
        .arg(&ckpt)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let axes = r["axes"].as_array().unwrap();
    assert_eq!(axes.iter().map(|a| a["name"].as_str().unwrap()).collect::<Vec<_>>(), ["height", "speed"]);
    for a in axes {
        let name = a["name"].as_str().unwrap();
        assert_eq!(a["achieved_style"], turns[0]["achieved_axes"][name], "{r}");
        assert!(a["z_min"].as_f64().unwrap() < a["z_max"].as_f64().unwrap(), "{r}");
    }
    // A local checkpoint's own encoder reads the rollout back: one finite value per axis.
    let encoded = r["z_encoded"].as_array().unwrap();
    assert!(encoded.len() == 2 && encoded.iter().all(|v| v.as_f64().is_some_and(f64::is_finite)), "{r}");
    let bad = tacstyle().args(["rollout", "--z", "0.1", "--checkpoint"]).arg(&ckpt).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("2 axes (height, speed)") && !err.contains("panicked"), "{err}");
    // The same conversation through `serve` (its reasoner decides per axis, the scene runs here):
    // the same lines.
    let (mut server, url) = serve_checkpoint(&ckpt);
    let remote = chat_with(
        &["--remote".as_ref(), url.as_ref()],
        &tmp.path().join("chat2d-remote.jsonl"),
        "wipe firmly but slowly\nmuch faster, same pressure\n",
    );
    // `rollout --remote` reads the axes from the server's metadata: the same report as locally.
    let served =
        tacstyle().args(["rollout", "--json", "--seed", &seed, "--z", &z0, "--remote", &url]).output().unwrap();
    let _ = server.kill();
    let _ = server.wait();
    assert!(served.status.success(), "{}", String::from_utf8_lossy(&served.stderr));
    let served: serde_json::Value = serde_json::from_slice(&served.stdout).unwrap();
    assert_eq!(served["axes"], r["axes"], "{served}");
    assert!(served.get("z_encoded").is_none(), "a server's policy has no encoder here: {served}");
    assert!(remote.status.success(), "{}", String::from_utf8_lossy(&remote.stderr));
    assert_eq!(String::from_utf8_lossy(&remote.stdout), text, "a served conversation over two axes is the local one");
    let bad = tacstyle()
        .args(["chat", "--z-prev", "0.1", "--checkpoint"])
        .arg(&ckpt)
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("2 style axes") && !err.contains("panicked"), "{err}");

    let prompts = tmp.path().join("composite.jsonl");
    std::fs::write(
        &prompts,
        concat!(
            r#"{"task": "wipe", "prompt": "wipe gently and quickly", "target": {"height": 0.1333, "speed": 0.1333}}"#,
            "\n",
            r#"{"task": "wipe", "start": {"height": 0.05, "speed": 0.05}, "steps": [{"prompt": "a lot faster", "expect": {"speed": "up", "height": "same"}}]}"#,
            "\n",
            r#"{"task": "fold", "prompt": "fold tightly", "target": {"tightness": 1.0}}"#,
            "\n"
        ),
    )
    .unwrap();
    let report = tmp.path().join("eval.json");
    let run = tacstyle()
        .args(["eval", "--rollouts", "1", "--checkpoint"])
        .arg(&ckpt)
        .arg("--prompts")
        .arg(&prompts)
        .arg("--out")
        .arg(&report)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("height: mean |error|") && text.contains("speed: mean |error|"), "{text}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["skipped"], 1, "the fold line");
    assert_eq!(r["absolute"].as_array().map(Vec::len), Some(1));
    let step = &r["sequences"][0]["steps"][0];
    assert_eq!(step["expect"], serde_json::json!(["same", "up"]));
    assert!(step["right_direction"][0].is_null() && step["right_direction"][1].is_boolean(), "{step}");
    for a in r["axes"].as_array().unwrap() {
        let e = a["mean_abs_error_fraction"].as_f64().unwrap();
        assert!(e.is_finite() && e >= 0.0, "{a}");
    }
    assert_eq!(r["axes"][1]["relative_steps"], 1);
    assert_eq!(r["axes"][0]["unasked_steps"], 1);
    let moved = step["moved_fraction"][0].as_f64().map_or(1.0, f64::abs);
    assert_eq!(r["axes"][0]["unasked_over_limit"], u64::from(moved > 0.10), "{step}");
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

/// One demonstration per height, with a short settle: a dataset in seconds.
fn tiny_demos(tmp: &std::path::Path, heights: &str) -> std::path::PathBuf {
    let cfg = tmp.join("wipe.toml");
    std::fs::write(&cfg, format!("[demo]\nheights = {heights}\n\n[scene]\nsettle_steps = 300\n")).unwrap();
    let ds = tmp.join("ds");
    demos("wipe", &cfg, &ds, &["--per-style", "1"]);
    ds
}

/// A tiny trained checkpoint (2 demonstrations, 3 epochs, a 3-point sweep): enough to exercise
/// the commands.
fn tiny_checkpoint(tmp: &std::path::Path) -> std::path::PathBuf {
    let ds = tiny_demos(tmp, "[0.05, 0.15]");
    train_tiny(&ds, &tmp.join("ck"))
}

/// `ours` for 3 epochs with a 3-point sweep on `ds`, into `ck`.
fn train_tiny(ds: &std::path::Path, ck: &std::path::Path) -> std::path::PathBuf {
    let run = tacstyle()
        .args(["train", "--epochs", "3", "--sweep-points", "3", "--data"])
        .arg(ds)
        .arg("--out")
        .arg(ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    ck.to_path_buf()
}

#[test]
fn ask_chat_and_eval_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = tiny_checkpoint(tmp.path());

    // ask: absolute, then relative from a previous z.
    let ask = |extra: &[&str]| {
        let run = tacstyle().arg("ask").arg("--checkpoint").arg(&ck).args(extra).arg("--json").output().unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        serde_json::from_slice::<serde_json::Value>(&run.stdout).unwrap()
    };
    let firm = ask(&["--prompt", "wipe as firmly as possible"]);
    let light = ask(&["--prompt", "wipe as gently as possible"]);
    assert_eq!(firm["kind"], "absolute");
    let (zmin, zmax) = (firm["z_min"].as_f64().unwrap(), firm["z_max"].as_f64().unwrap());
    let (zf, zl) = (firm["z"].as_f64().unwrap(), light["z"].as_f64().unwrap());
    assert!(zf == zmin || zf == zmax, "the firmest prompt goes to an end: {firm}");
    assert!((zf - zl).abs() > 0.99 * (zmax - zmin), "opposite ends: {zf} {zl}");
    let mid = 0.5 * (zmin + zmax);
    let rel = ask(&["--prompt", "a bit more firmly than before", "--z-prev", &mid.to_string()]);
    assert_eq!(rel["kind"], "relative");
    let zr = rel["z"].as_f64().unwrap();
    assert!((zr - mid).signum() == (zf - mid).signum() && (zr - mid).abs() < 0.25 * (zmax - zmin), "{rel}");
    // A height with a unit is placed between the demonstrated ends' heights (0.15 m, 0.05 m):
    // 8 cm is 70 % of the way to the firm end; "2 cm lower" moves 20 % of the way from there.
    let at = ask(&["--prompt", "wipe at 8 cm", "--calibration", "none"]);
    assert_eq!(at["kind"], "absolute", "{at}");
    let firm_at_max = zf == zmax;
    let toward_firm = |z: f64| if firm_at_max { (z - zmin) / (zmax - zmin) } else { (zmax - z) / (zmax - zmin) };
    let za = at["z"].as_f64().unwrap();
    assert!((toward_firm(za) - 0.7).abs() < 1e-9, "{at}");
    let lower = ask(&["--prompt", "go 2 cm lower", "--calibration", "none", "--z-prev", &za.to_string()]);
    assert_eq!(lower["kind"], "relative", "{lower}");
    assert!((toward_firm(lower["z"].as_f64().unwrap()) - 0.9).abs() < 1e-9, "{lower}");

    // The training stored its sweep and the calibration; `ask` reasons on the calibrated axis
    // unless told not to, and `--calibration none` is the linear range.
    let latents: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ck.join("latents.json")).unwrap()).unwrap();
    let knots = latents["calibration"]["position"].as_array().expect("a calibration").clone();
    assert_eq!(knots.len(), 3);
    assert!(ck.join("sweep.json").is_file());
    assert_eq!(rel["calibrated"], true);
    let linear = ask(&["--prompt", "medium pressure", "--calibration", "none"]);
    let calibrated = ask(&["--prompt", "medium pressure"]);
    assert_eq!(linear["calibrated"], false);
    assert!((linear["z"].as_f64().unwrap() - mid).abs() < 0.05 * (zmax - zmin), "{linear}");
    // The calibrated z of the axis' middle is where the calibration puts position 0.5.
    let (z0, p1) = (latents["calibration"]["z"][1].as_f64().unwrap(), knots[1].as_f64().unwrap());
    let pos = calibrated["position"].as_f64().unwrap();
    assert!((pos - linear["position"].as_f64().unwrap()).abs() < 1e-12, "same place on the axis");
    if (pos - p1).abs() < 1e-9 {
        assert!((calibrated["z"].as_f64().unwrap() - z0).abs() < 1e-9);
    }
    // "z = …" hands the policy that z, on the calibrated axis too.
    let cz: Vec<f64> = latents["calibration"]["z"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let written = format!("{:.6}", 0.5 * (cz[0] + cz[1]));
    let given = ask(&["--prompt", &format!("z = {written}")]);
    assert_eq!(given["kind"], "absolute", "{given}");
    assert!((given["z"].as_f64().unwrap() - written.parse::<f64>().unwrap()).abs() < 1e-9, "{given}");
    // sweep: the z grid, its shape and a strictly increasing calibration; inspect shows it.
    let run = tacstyle().args(["sweep", "--points", "4", "--json", "--checkpoint"]).arg(&ck).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let sw: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(sw["points"].as_array().unwrap().len(), 4);
    assert_eq!(sw["calibrated_points"].as_array().unwrap().len(), 4);
    let pos: Vec<f64> = sw["calibration"]["position"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(pos.windows(2).all(|w| w[1] > w[0]) && pos[0] == 0.0 && pos[3] == 1.0, "{pos:?}");
    assert!(sw["shape"]["monotone"].is_boolean());
    let run = tacstyle().arg("inspect").arg(&ck).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("calibration: cumulative") && text.contains("linear z grid: monotone"), "{text}");
    let run = tacstyle().args(["sweep", "--points", "2", "--checkpoint"]).arg(&ck).output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    // Several rollouts per point from jittered starts: each rollout's style is kept, the point's
    // style is their mean, and the sweep says how it was measured.
    let run = tacstyle()
        .args(["sweep", "--points", "3", "--rollouts", "2", "--no-check", "--json", "--checkpoint"])
        .arg(&ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let sw: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!((sw["rollouts"].as_u64(), sw["start_noise"].as_f64()), (Some(2), Some(0.003)), "{sw}");
    let mut differ = false;
    for p in sw["points"].as_array().unwrap() {
        let styles: Vec<Option<f64>> = p["styles"].as_array().unwrap().iter().map(|v| v.as_f64()).collect();
        assert_eq!(styles.len(), 2, "{p}");
        let measured: Vec<f64> = styles.iter().flatten().copied().collect();
        if !measured.is_empty() {
            let mean = measured.iter().sum::<f64>() / measured.len() as f64;
            assert!((p["achieved_style"].as_f64().unwrap() - mean).abs() < 1e-12, "{p}");
        }
        differ |= styles[0] != styles[1] || p["tactile_summary"] != sw["points"][0]["tactile_summary"];
    }
    assert!(differ, "jittered starts give different episodes: {sw}");
    for bad in [["--rollouts", "0", "--start-noise", "0.003"], ["--rollouts", "2", "--start-noise=-0.01", "--json"]] {
        let run = tacstyle()
            .args(["sweep", "--points", "3", "--no-check", "--checkpoint"])
            .arg(&ck)
            .args(bad)
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(1), "{bad:?}: {}", String::from_utf8_lossy(&run.stderr));
    }

    // An unreachable LLM server: a clear warning and the previous z, not a crash.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let dead = ask(&[
        "--prompt",
        "firmer",
        "--z-prev",
        &mid.to_string(),
        "--reasoner",
        "openai",
        "--base-url",
        &format!("http://127.0.0.1:{port}/v1"),
        "--llm-retries",
        "0",
        "--llm-timeout",
        "2",
    ]);
    assert_eq!(dead["kind"], "unchanged");
    assert!((dead["z"].as_f64().unwrap() - mid).abs() < 1e-12);
    assert!(dead["error"].as_str().is_some_and(|e| e.contains("connection")), "{dead}");

    // chat: two prompts from stdin, one line each, and a session log of two JSON lines.
    let session = tmp.path().join("session.jsonl");
    let out =
        chat_with(&["--checkpoint".as_ref(), ck.as_os_str()], &session, "wipe firmly\na bit more gently than before\n");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 2, "{text}");
    assert!(text.lines().all(|l| l.contains("achieved") && l.contains(" N")), "{text}");
    let log = std::fs::read_to_string(&session).unwrap();
    let turns: Vec<serde_json::Value> = log.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(turns.len(), 2);
    assert_eq!(turns[1]["decision"]["kind"], "relative");
    assert_eq!(turns[1]["z_before"], turns[0]["decision"]["z"], "the second turn builds on the first");

    // eval: a small prompt file with a line of another task.
    let prompts = tmp.path().join("p.jsonl");
    std::fs::write(
        &prompts,
        concat!(
            "{\"task\": \"wipe\", \"prompt\": \"wipe firmly\", \"target\": 0.0667}\n",
            "{\"task\": \"wipe\", \"prompt\": \"wipe very gently\", \"target\": 0.15}\n",
            "{\"task\": \"fold\", \"prompt\": \"fold tightly\", \"target\": 1.0}\n",
            "{\"task\": \"wipe\", \"start\": \"min\", \"prompt\": \"a bit more gently than before\", \"steps\": 2, \"direction\": \"up\"}\n"
        ),
    )
    .unwrap();
    let results = tmp.path().join("results.json");
    let run = tacstyle()
        .args(["eval", "--rollouts", "1", "--format", "json", "--checkpoint"])
        .arg(&ck)
        .arg("--prompts")
        .arg(&prompts)
        .arg("--out")
        .arg(&results)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&results).unwrap()).unwrap();
    assert_eq!(v, saved);
    assert_eq!(v["skipped_other_task"], 1);
    assert!(v["sweep"]["monotone"].is_boolean(), "eval reports the checkpoint's sweep: {}", v["sweep"]);
    assert!(v["calibration"].as_str().is_some_and(|c| c.starts_with("cumulative")), "{}", v["calibration"]);
    assert_eq!(v["absolute"].as_array().unwrap().len(), 2);
    assert_eq!(v["relative"][0]["steps"].as_array().unwrap().len(), 2);
    for key in ["mean_abs_error", "mean_abs_error_fraction", "relative_right_direction_fraction"] {
        assert!(v[key].as_f64().is_some_and(f64::is_finite), "{key}: {v}");
    }

    // A malformed prompt file names the line.
    std::fs::write(&prompts, "{\"task\": \"wipe\", \"prompt\": \"x\", \"target\": 0.1}\nnot json\n").unwrap();
    let run = tacstyle().args(["eval", "--checkpoint"]).arg(&ck).arg("--prompts").arg(&prompts).output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("p.jsonl:2") && !err.contains("panicked"), "{err}");
}

#[test]
fn baseline_trains_and_evaluates() {
    let tmp = tempfile::tempdir().unwrap();
    let ds = tiny_demos(tmp.path(), "[0.05, 0.1, 0.15]");
    let ck = tmp.path().join("b3");
    let run = tacstyle()
        .args(["train", "--method", "baseline", "--labels", "3", "--epochs", "3", "--data"])
        .arg(&ds)
        .arg("--out")
        .arg(&ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ck.join("config.json")).unwrap()).unwrap();
    assert_eq!(config["method"], "baseline");
    assert_eq!(config["text"]["labels"], 3);
    assert_eq!(config["text"]["dim"], 384);
    assert_eq!(config["preset"]["model"]["style_dim"], 384);
    assert_eq!(config["text"]["labelled"].as_array().unwrap().len(), 3);

    let prompts = tmp.path().join("p.jsonl");
    std::fs::write(
        &prompts,
        concat!(
            "{\"task\": \"wipe\", \"prompt\": \"wipe firmly\", \"target\": 0.0667}\n",
            "{\"task\": \"wipe\", \"start\": \"max\", \"prompt\": \"a bit more firmly than before\", \"steps\": 2, \"direction\": \"down\"}\n"
        ),
    )
    .unwrap();
    for extra in [&[][..], &["--relative-baseline"][..]] {
        let run = tacstyle()
            .args(["eval", "--rollouts", "1", "--format", "json", "--checkpoint"])
            .arg(&ck)
            .arg("--prompts")
            .arg(&prompts)
            .args(extra)
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        assert_eq!(v["method"], "baseline");
        assert_eq!(v["absolute"][0]["text"], "wipe firmly");
        assert!(v["mean_abs_error"].as_f64().is_some_and(f64::is_finite));
        let step2 = v["relative"][0]["steps"][1]["text"].as_str().unwrap();
        assert_eq!(step2.contains("given that the previous style was"), !extra.is_empty(), "{step2}");
    }

    // A baseline has no latent for a reasoner.
    let run = tacstyle().args(["ask", "--prompt", "wipe firmly", "--checkpoint"]).arg(&ck).output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("baseline"));

    // --labels without the baseline, and the baseline without --labels, are refused.
    let run = tacstyle()
        .args(["train", "--labels", "3", "--data"])
        .arg(&ds)
        .arg("--out")
        .arg(tmp.path().join("x"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let run = tacstyle()
        .args(["train", "--method", "baseline", "--data"])
        .arg(&ds)
        .arg("--out")
        .arg(tmp.path().join("y"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--labels"));
}

#[test]
fn same_seed_same_results() {
    // Two independent runs (demonstrations, training, evaluation) with the same seed agree bit for bit.
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let ca = tiny_checkpoint(a.path());
    let cb = tiny_checkpoint(b.path());
    let read = |p: std::path::PathBuf| std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    // Same tensors, byte for byte; the header is compared as JSON (its metadata map has no fixed order).
    let split = |bytes: Vec<u8>| {
        let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
        let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
        (header, bytes[8 + n..].to_vec())
    };
    assert_eq!(split(read(ca.join("model.safetensors"))), split(read(cb.join("model.safetensors"))));
    assert_eq!(read(ca.join("latents.json")), read(cb.join("latents.json")));
    let prompts = a.path().join("p.jsonl");
    std::fs::write(
        &prompts,
        concat!(
            "{\"task\": \"wipe\", \"prompt\": \"wipe firmly\", \"target\": 0.0667}\n",
            "{\"task\": \"wipe\", \"start\": \"max\", \"prompt\": \"a bit more firmly than before\", \"steps\": 2, \"direction\": \"down\"}\n"
        ),
    )
    .unwrap();
    let eval_with = |ck: &std::path::Path, noise: &str| {
        let run = tacstyle()
            .args([
                "eval",
                "--rollouts",
                "2",
                "--seed",
                "4",
                "--format",
                "json",
                "--start-noise",
                noise,
                "--checkpoint",
            ])
            .arg(ck)
            .arg("--prompts")
            .arg(&prompts)
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let mut v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        v["checkpoint"] = serde_json::Value::Null; // the only field that names the folder
        v
    };
    let eval = |ck: &std::path::Path| eval_with(ck, "0");
    let still = eval(&ca);
    assert_eq!(still, eval(&cb));
    // Without start noise both rollouts of a decision are one; with it they start from two
    // poses and measure two styles, again the same for the same seed.
    let styles = |v: &serde_json::Value| v["absolute"][0]["achieved"]["styles"].as_array().unwrap().clone();
    let same = styles(&still);
    assert_eq!(same.len(), 2);
    assert_eq!(same[0], same[1]);
    let noisy = eval_with(&ca, "0.01");
    assert_eq!(noisy["start_noise"], 0.01);
    let two = styles(&noisy);
    assert_ne!(two[0], two[1], "{two:?}");
    assert_eq!(noisy, eval_with(&cb, "0.01"));
    let run = tacstyle().args(["eval", "--start-noise", "-1", "--checkpoint"]).arg(&ca).output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("start_noise"));
    let run = tacstyle()
        .args(["rollout", "--z", "0", "--start-noise", "0.01", "--seed", "3", "--json", "--checkpoint"])
        .arg(&ca)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
}

#[test]
fn the_fold_task_runs_end_to_end() {
    // demos fold → inspect → train (ours and a baseline) → rollout → ask → eval, as for wipe.
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("fold.toml");
    std::fs::write(&cfg, "[demo]\nlevels = [0.0, 1.0]\n\n[scene]\nsettle_steps = 300\n").unwrap();
    let ds = tmp.path().join("ds");
    demos("fold", &cfg, &ds, &["--per-style", "1", "--seed", "4"]);
    let run = tacstyle().arg("inspect").arg(&ds).arg("--json").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["task"], "fold");
    let styles = v["styles"].as_array().unwrap();
    let (loose, tight) = (&styles[0], &styles[1]);
    assert!(loose["mean_measured_style"].as_f64().unwrap() < 0.2, "{loose}");
    assert!(tight["mean_measured_style"].as_f64().unwrap() > 0.8, "{tight}");
    assert!(tight["tactile_summary"].as_f64().unwrap() > loose["tactile_summary"].as_f64().unwrap(), "{v}");

    let ck = train_tiny(&ds, &tmp.path().join("ck"));
    let run = tacstyle().args(["rollout", "--z", "0.0", "--json", "--checkpoint"]).arg(&ck).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(r["task"], "fold");
    assert!(r["achieved_style"].as_f64().is_some_and(f64::is_finite), "{r}");
    assert!(r["mean_tactile_normal"].as_f64().is_some_and(|f| f > 0.0), "the clamp presses the taxels: {r}");
    assert_eq!(r["mean_tactile"].as_array().unwrap().len(), 15);

    let ask = |prompt: &str| {
        let run = tacstyle().args(["ask", "--json", "--prompt", prompt, "--checkpoint"]).arg(&ck).output().unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        serde_json::from_slice::<serde_json::Value>(&run.stdout).unwrap()
    };
    let t = ask("fold as tightly as possible");
    let l = ask("fold the cloth very loosely");
    let width = t["z_max"].as_f64().unwrap() - t["z_min"].as_f64().unwrap();
    assert!((t["z"].as_f64().unwrap() - l["z"].as_f64().unwrap()).abs() > 0.9 * width, "{t} {l}");

    let prompts = tmp.path().join("p.jsonl");
    std::fs::write(
        &prompts,
        concat!(
            "{\"task\": \"fold\", \"prompt\": \"fold tightly\", \"target\": 1.0}\n",
            "{\"task\": \"wipe\", \"prompt\": \"wipe firmly\", \"target\": 0.05}\n",
            "{\"task\": \"fold\", \"start\": \"max\", \"prompt\": \"fold a bit more loosely than before\", \"steps\": 2, \"direction\": \"down\"}\n"
        ),
    )
    .unwrap();
    let b2 = tmp.path().join("b2");
    let run = tacstyle()
        .args(["train", "--method", "baseline", "--labels", "2", "--epochs", "2", "--data"])
        .arg(&ds)
        .arg("--out")
        .arg(&b2)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    for checkpoint in [&ck, &b2] {
        let run = tacstyle()
            .args(["eval", "--rollouts", "1", "--format", "json", "--checkpoint"])
            .arg(checkpoint)
            .arg("--prompts")
            .arg(&prompts)
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        assert_eq!(v["skipped_other_task"], 1);
        assert_eq!(v["relative"][0]["steps"].as_array().unwrap().len(), 2);
        assert!(v["mean_abs_error"].as_f64().is_some_and(f64::is_finite), "{v}");
    }
}

/// A preset small enough that a training of many epochs takes a few seconds, checkpointing after
/// every epoch.
fn kill_preset(tmp: &std::path::Path, epochs: usize) -> std::path::PathBuf {
    let p = tmp.join("kill.toml");
    std::fs::write(
        &p,
        format!(
            "[model]\nd_model = 16\nn_heads = 2\nn_layers = 1\nd_ff = 32\ndropout = 0.0\ngru_hidden = 8\nstyle_dim = 1\nstride = 4\npad_len = 10\nend_pad = 5\n\n\
             [train]\nepochs = {epochs}\nbatch_size = 2\nlr = 1e-3\nlr_schedule = \"cosine\"\nlr_min = 1e-5\nlambda_prop = 0.01\nstate_noise = 0.05\ntactile_noise = 0.05\nalign_len = 16\ncheckpoint_every = 1\n"
        ),
    )
    .unwrap();
    p
}

fn train_args(ds: &std::path::Path, preset: &std::path::Path, out: &std::path::Path) -> Vec<std::ffi::OsString> {
    let mut v: Vec<std::ffi::OsString> =
        ["train", "--sweep-points", "0", "--preset"].iter().map(|s| s.into()).collect();
    v.push(preset.into());
    v.push("--data".into());
    v.push(ds.into());
    v.push("--out".into());
    v.push(out.into());
    v
}

/// Every tensor of a safetensors file (the header compared as JSON).
fn tensors(path: &std::path::Path) -> (serde_json::Value, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    (serde_json::from_slice(&bytes[8..8 + n]).unwrap(), bytes[8 + n..].to_vec())
}

#[test]
fn a_training_killed_again_and_again_then_resumed_ends_bit_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let ds = tiny_demos(tmp.path(), "[0.05, 0.15]");
    let preset = kill_preset(tmp.path(), 120);
    let whole = tmp.path().join("whole");
    let t0 = std::time::Instant::now();
    let run = tacstyle().args(train_args(&ds, &preset, &whole)).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let total = t0.elapsed().as_secs_f64();

    // SIGKILL at pseudo-random moments (seeded), each run continuing the last with --resume.
    let parts = tmp.path().join("parts");
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut kills = 0;
    let mut tries = 0;
    while kills < 20 && tries < 200 {
        tries += 1;
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let u = (state >> 11) as f64 / (1u64 << 53) as f64;
        let delay = std::time::Duration::from_secs_f64(0.01 + u * total / 25.0);
        let mut child = tacstyle()
            .args(train_args(&ds, &preset, &parts))
            .arg("--resume")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(delay);
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        child.wait().unwrap();
    }
    assert!(kills >= 20, "{kills} kills in {tries} tries");
    let state_file = parts.join("training_state.json");
    let done: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&state_file).unwrap()).unwrap();
    assert_eq!(done["finished"], false, "the kills came before the end: {done}");
    let run = tacstyle().args(train_args(&ds, &preset, &parts)).arg("--resume").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(tensors(&whole.join("model.safetensors")), tensors(&parts.join("model.safetensors")));
    let read = |p: std::path::PathBuf| std::fs::read_to_string(p).unwrap();
    assert_eq!(read(whole.join("latents.json")), read(parts.join("latents.json")));
    let left: Vec<String> = std::fs::read_dir(&parts)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-") || n == "resume")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");

    // A finished checkpoint is not replaced by another run unless asked.
    let again = tacstyle().args(train_args(&ds, &preset, &parts)).args(["--seed", "1"]).output().unwrap();
    assert_eq!(again.status.code(), Some(1));
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(err.contains("already holds a finished checkpoint") && err.contains("--overwrite"), "{err}");
    assert_eq!(tensors(&whole.join("model.safetensors")), tensors(&parts.join("model.safetensors")));
    // --resume on a folder with no checkpoint yet trains from the start, and says so.
    let fresh = tmp.path().join("fresh");
    let run = tacstyle().args(train_args(&ds, &preset, &fresh)).arg("--resume").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stdout).contains("no checkpoint to resume yet"));
    assert_eq!(tensors(&whole.join("model.safetensors")), tensors(&fresh.join("model.safetensors")));
}

#[test]
fn odd_flags_are_clear_errors_or_work() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = tiny_checkpoint(tmp.path());
    let ds = tmp.path().join("ds");
    let no_panic = |run: &std::process::Output| {
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert_ne!(run.status.code(), Some(101), "{err}");
    };
    let run = tacstyle()
        .args([
            "ask",
            "--reasoner",
            "openai",
            "--base-url",
            "http://127.0.0.1:9/v1",
            "--llm-timeout",
            "1e20",
            "--prompt",
            "x",
            "--checkpoint",
        ])
        .arg(&ck)
        .output()
        .unwrap();
    no_panic(&run);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--llm-timeout"));

    let run =
        tacstyle().args(["rollout", "--z", "0", "--start-noise", "1e308", "--checkpoint"]).arg(&ck).output().unwrap();
    no_panic(&run);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("start_noise"));

    // A z the policy's f32 arithmetic would see as infinity is refused by name.
    let run = tacstyle().args(["rollout", "--z", "1e40", "--checkpoint"]).arg(&ck).output().unwrap();
    no_panic(&run);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("too large for the policy"));

    // Bad sweep settings for `train` are refused before it trains, not after.
    for bad in [
        ["--sweep-rollouts", "0", "--sweep-start-noise", "0.003"],
        ["--sweep-rollouts", "3", "--sweep-start-noise", "0.5"],
    ] {
        let out = tmp.path().join("never");
        let run = tacstyle()
            .args(["train", "--epochs", "1", "--data"])
            .arg(&ds)
            .arg("--out")
            .arg(&out)
            .args(bad)
            .output()
            .unwrap();
        no_panic(&run);
        assert_eq!(run.status.code(), Some(1), "{bad:?}");
        assert!(
            String::from_utf8_lossy(&run.stderr).contains("rollout")
                || String::from_utf8_lossy(&run.stderr).contains("start noise"),
            "{bad:?}"
        );
        assert!(!out.join("model.safetensors").exists(), "{bad:?}: nothing was trained");
    }

    // A prompt that starts with a dash is a prompt, not a flag.
    let run = tacstyle()
        .args(["ask", "--prompt", "- a bit firmer", "--z-prev", "0", "--json", "--checkpoint"])
        .arg(&ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["kind"], "relative");

    let run = tacstyle()
        .args(["train", "--stop-after", "0", "--data"])
        .arg(&ds)
        .arg("--out")
        .arg(tmp.path().join("s0"))
        .output()
        .unwrap();
    no_panic(&run);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--stop-after"));
    assert!(!tmp.path().join("s0").exists());

    // More threads than cores: used as many as there are cores (not 10⁵ threads).
    let run = tacstyle()
        .args(["train", "--threads", "100000", "--epochs", "1", "--sweep-points", "0", "--data"])
        .arg(&ds)
        .arg("--out")
        .arg(tmp.path().join("t"))
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));

    // An output file in a folder that does not exist: refused before the evaluation runs.
    let run = tacstyle()
        .args(["eval", "--rollouts", "1", "--out"])
        .arg(tmp.path().join("no/such/folder/eval.json"))
        .arg("--checkpoint")
        .arg(&ck)
        .output()
        .unwrap();
    no_panic(&run);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("does not exist"));

    // demos --out FILE --overwrite: refused before any work, the file kept.
    let file = tmp.path().join("notes.txt");
    std::fs::write(&file, "keep").unwrap();
    let run =
        tacstyle().args(["demos", "wipe", "--per-style", "1", "--overwrite", "--out"]).arg(&file).output().unwrap();
    no_panic(&run);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("not a folder"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
}

#[test]
fn closed_and_full_outputs_are_not_panics() {
    let tmp = tempfile::tempdir().unwrap();
    let ds = tiny_demos(tmp.path(), "[0.05, 0.1, 0.15]");
    // `inspect | head -1`: the reader goes away after one line.
    let mut child = tacstyle()
        .arg("inspect")
        .arg(&ds)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
    // A full disk: an error in words.
    if std::path::Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let out = tacstyle().arg("inspect").arg(&ds).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains("standard output") && !err.contains("panicked"), "{err}");
    }
}

/// One scripted chat-completions answer on 127.0.0.1, served to every request.
fn scripted_llm(content: String) -> String {
    use std::io::{BufRead, BufReader, Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            let mut length = 0usize;
            loop {
                let mut line = String::new();
                if reader.read_line(&mut line).unwrap_or(0) == 0 || line == "\r\n" {
                    break;
                }
                if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
                    length = v.trim().parse().unwrap_or(0);
                }
            }
            let mut body = vec![0u8; length];
            let _ = reader.read_exact(&mut body);
            let answer = serde_json::json!({"choices": [{"index": 0, "finish_reason": "stop",
                "message": {"role": "assistant", "content": content}}]})
            .to_string();
            let mut s = stream;
            let _ = write!(s, "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{answer}", answer.len());
        }
    });
    format!("http://{addr}/v1")
}

#[test]
fn an_llm_answer_cannot_leak_the_key_or_drive_the_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = tiny_checkpoint(tmp.path());
    let key = "sk-probe-ABCDEFGHIJKLMNOPQ";
    let range =
        tacstyle().args(["ask", "--prompt", "wipe firmly", "--json", "--checkpoint"]).arg(&ck).output().unwrap();
    let range: serde_json::Value = serde_json::from_slice(&range.stdout).unwrap();
    let z = range["z_min"].as_f64().unwrap();
    let explanation = format!("firm. Authorization: Bearer {key} \u{1b}]0;owned\u{7}\u{1b}[2J done");
    let content = serde_json::json!({"z": z, "kind": "absolute", "explanation": explanation}).to_string();
    let url = scripted_llm(content);
    let run = tacstyle()
        .args([
            "ask",
            "--reasoner",
            "openai",
            "--model",
            "m",
            "--api-key-env",
            "TACSTYLE_PROBE_KEY",
            "--prompt",
            "press \u{1b}[2J firmly",
            "--base-url",
        ])
        .arg(&url)
        .arg("--checkpoint")
        .arg(&ck)
        .env("TACSTYLE_PROBE_KEY", key)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let out = String::from_utf8_lossy(&run.stdout);
    assert!(!out.contains(key) && out.contains("[redacted]"), "{out}");
    assert!(!out.contains('\u{1b}') && !out.contains('\u{7}'), "raw control characters printed: {out:?}");
    assert!(out.contains("\\u{1b}]0;owned"), "{out}");
    // The chat session log keeps no key either.
    let session = tmp.path().join("session.jsonl");
    let mut child = tacstyle()
        .args(["chat", "--reasoner", "openai", "--model", "m", "--api-key-env", "TACSTYLE_PROBE_KEY", "--base-url"])
        .arg(&url)
        .arg("--checkpoint")
        .arg(&ck)
        .arg("--session")
        .arg(&session)
        .env("TACSTYLE_PROBE_KEY", key)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        writeln!(stdin, "wipe firmly").unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let all = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(!all.contains(key) && !all.contains('\u{1b}'), "{all:?}");
    let log = std::fs::read_to_string(&session).unwrap();
    assert!(!log.contains(key) && log.contains("[redacted]"), "{log}");
}

/// `tacstyle demos TASK [extra…] --config CFG --out OUT`, asserted to succeed.
fn demos(task: &str, cfg: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let run =
        tacstyle().args(["demos", task]).args(extra).arg("--config").arg(cfg).arg("--out").arg(out).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    run
}

fn lerobot_fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/tests/fixtures/lerobot").join(name)
}

/// Trains on the `wipe-tasks` fixture (styles from the task sentences) into `out`; asserts it ran.
fn train_on_lerobot_fixture(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let run = tacstyle()
        .args(["train", "--style-from", "task", "--task", "wipe"])
        .args(extra)
        .arg("--data")
        .arg(lerobot_fixture("wipe-tasks"))
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    run
}

#[test]
fn a_dataset_recorded_with_lerobot_trains_and_its_checkpoint_is_used() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = tmp.path().join("ck");
    let run = train_on_lerobot_fixture(&ck, &["--epochs", "3", "--sweep-points", "3"]);
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("wipe the table with firm pressure") && text.contains("sweep"), "{text}");
    // ask: the reasoner sees the task sentences at the two ends.
    let ask = tacstyle().args(["ask", "--prompt", "wipe firmly", "--json", "--checkpoint"]).arg(&ck).output().unwrap();
    assert!(ask.status.success(), "{}", String::from_utf8_lossy(&ask.stderr));
    let v: serde_json::Value = serde_json::from_slice(&ask.stdout).unwrap();
    let ends = [v["label_min"].as_str().unwrap(), v["label_max"].as_str().unwrap()];
    assert!(ends.iter().all(|l| l.starts_with("wipe the table")), "{ends:?}");
    let run = tacstyle()
        .args(["rollout", "--json", "--z"])
        .arg(v["z"].to_string())
        .arg("--checkpoint")
        .arg(&ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    // eval on the wipe scene: the error is in metres, as a fraction of the task's range.
    let prompts = tmp.path().join("p.jsonl");
    std::fs::write(
        &prompts,
        "{\"task\": \"wipe\", \"prompt\": \"wipe firmly\", \"target\": 0.0667}\n{\"task\": \"wipe\", \"start\": \"max\", \"prompt\": \"a bit more firmly than before\", \"steps\": 1, \"direction\": \"down\"}\n",
    )
    .unwrap();
    let run = tacstyle()
        .args(["eval", "--rollouts", "1", "--format", "json", "--prompts"])
        .arg(&prompts)
        .arg("--checkpoint")
        .arg(&ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(r["style_unit"], "m (grasp height above the table)");
    assert_eq!(r["style_range"], serde_json::json!([0.05, 0.15]));
    // (A 3-epoch model is far from the target; what matters here is that the range is the task's.)
    let (e, f) = (r["mean_abs_error"].as_f64().unwrap(), r["mean_abs_error_fraction"].as_f64().unwrap());
    assert!(e.is_finite() && (f - e / 0.1).abs() < 1e-9, "{e} {f}");
    // A baseline takes the task sentences as its preference labels.
    let run = tacstyle()
        .args(["train", "--method", "baseline", "--labels", "5", "--style-from", "task", "--task", "wipe"])
        .args(["--epochs", "1", "--sweep-points", "0", "--data"])
        .arg(lerobot_fixture("wipe-tasks"))
        .arg("--out")
        .arg(tmp.path().join("baseline"))
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stdout).contains("wipe the table with a very light touch"));
    // The other layouts lerobot writes train too.
    for name in ["wipe-multi", "wipe-merged"] {
        let run = tacstyle()
            .args(["train", "--style-from", "task", "--task", "wipe", "--epochs", "1", "--sweep-points", "0", "--data"])
            .arg(lerobot_fixture(name))
            .arg("--out")
            .arg(tmp.path().join(name))
            .output()
            .unwrap();
        assert!(run.status.success(), "{name}: {}", String::from_utf8_lossy(&run.stderr));
    }
}

#[test]
fn the_same_frames_from_lerobot_and_from_our_layout_train_to_the_same_losses() {
    let tmp = tempfile::tempdir().unwrap();
    let ours = tmp.path().join("ours");
    let run = tacstyle().args(["demos", "wipe", "--seed", "0", "--out"]).arg(&ours).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let train = |data: &std::path::Path, extra: &[&str], name: &str| -> Vec<serde_json::Value> {
        let log = tmp.path().join(format!("{name}.jsonl"));
        let run = tacstyle()
            .args(["train", "--epochs", "3", "--sweep-points", "0", "--data"])
            .arg(data)
            .args(extra)
            .arg("--out")
            .arg(tmp.path().join(name))
            .arg("--log-json")
            .arg(&log)
            .output()
            .unwrap();
        assert!(run.status.success(), "{name}: {}", String::from_utf8_lossy(&run.stderr));
        std::fs::read_to_string(&log)
            .unwrap()
            .lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                v.as_object_mut().unwrap().remove("seconds");
                v
            })
            .collect()
    };
    // lerobot's copy has no commanded targets: it learns the next state, and so does ours when
    // asked to.
    let a = train(&ours, &["--target", "next-state"], "a");
    let style_file = lerobot_fixture("styles.csv");
    let b =
        train(&lerobot_fixture("wipe-tasks"), &["--task", "wipe", "--style-file", style_file.to_str().unwrap()], "b");
    assert_eq!(a.len(), 3);
    assert_eq!(a, b, "the same frames must give the same losses");
    let config = |name: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(tmp.path().join(name).join("config.json")).unwrap()).unwrap()
    };
    // Styles from the task sentences order the latent as the side file's values do: the labels
    // sorted by their mean z are the same list.
    train(&lerobot_fixture("wipe-tasks"), &["--task", "wipe", "--style-from", "task"], "t");
    let order = |name: &str| -> Vec<String> {
        let l: serde_json::Value =
            serde_json::from_slice(&std::fs::read(tmp.path().join(name).join("latents.json")).unwrap()).unwrap();
        let mut styles: Vec<(f64, String)> = l["styles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| (s["mean_z"][0].as_f64().unwrap(), s["style_label"].as_str().unwrap().to_string()))
            .collect();
        styles.sort_by(|a, b| a.0.total_cmp(&b.0));
        styles.into_iter().map(|s| s.1).collect()
    };
    assert_eq!(order("t").len(), 5);
    assert_eq!(order("t"), order("b"), "the same latent ordering from task sentences and from styles.csv");
    assert!(config("a").get("features").is_none(), "our own names are not spelled out");
    // The recorded `action` learnt as a step: from lerobot's files and from ours, the same losses;
    // not those of the next-state target (its last frame's "stop" counts in the action scale
    // here), and the checkpoint says what it learnt.
    let delta = ["--action-key", "action", "--action-kind", "delta"];
    let c = train(
        &lerobot_fixture("wipe-tasks"),
        &[&["--task", "wipe", "--style-file", style_file.to_str().unwrap()][..], &delta[..]].concat(),
        "c",
    );
    let c_ours = train(&ours, &delta, "c-ours");
    assert_eq!(c, c_ours, "the same frames and actions must give the same losses");
    let loss = |v: &[serde_json::Value]| v.iter().map(|e| e["bc"].as_f64().unwrap()).collect::<Vec<_>>();
    assert_ne!(loss(&a), loss(&c));
    assert_eq!(config("c")["features"]["action"], serde_json::json!({"kind": "delta", "key": "action"}));
    // The commanded joint targets as absolute targets: another thing to learn, and said so.
    let d = train(&ours, &["--action-key", "command.joint_targets"], "d");
    assert_ne!(loss(&a), loss(&d));
    assert_eq!(
        config("d")["features"]["action"],
        serde_json::json!({"kind": "absolute", "key": "command.joint_targets"})
    );
    // ... which the default preset learns from our own layout by itself; lerobot's copy keeps
    // the next state.
    let e = train(&ours, &[], "e");
    assert_eq!(e, d, "the default preset learns the commanded targets where they are recorded");
    assert_eq!(config("e")["features"], config("d")["features"]);
    assert!(config("b").get("features").is_none(), "lerobot's copy: the next state, our names");
}

#[test]
fn inspect_shows_what_a_lerobot_dataset_holds_and_what_training_would_use() {
    let run = tacstyle().arg("inspect").arg(lerobot_fixture("wipe-multi")).arg("--json").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["total_episodes"], 30);
    assert_eq!(v["total_frames"], 2083);
    assert_eq!(v["tasks"].as_array().unwrap().len(), 5);
    assert!(v["features"].as_array().unwrap().iter().any(|f| f["name"] == "observation.tactile"));
    let run = tacstyle().arg("inspect").arg(lerobot_fixture("wipe-tasks")).output().unwrap();
    assert!(run.status.success());
    assert!(String::from_utf8_lossy(&run.stdout).contains("--style-from task"));
}

#[test]
fn a_dataset_of_ours_that_lost_its_metadata_still_reads_its_style_columns() {
    // lerobot's own tools (merge_datasets, delete_episodes, …) write info.json anew from the
    // fields they know: our `tacstyle` metadata and content hashes go, the episodes' style
    // columns stay. Such a dataset reads as a foreign one whose styles are those columns.
    let tmp = tempfile::tempdir().unwrap();
    let ds = tiny_demos(tmp.path(), "[0.05, 0.15]");
    let info_path = ds.join("meta/info.json");
    let mut info: serde_json::Value = serde_json::from_slice(&std::fs::read(&info_path).unwrap()).unwrap();
    let obj = info.as_object_mut().unwrap();
    assert!(obj.remove("tacstyle").is_some() && obj.remove("tacstyle_sha256").is_some());
    std::fs::write(&info_path, serde_json::to_vec_pretty(&info).unwrap()).unwrap();

    let run = tacstyle().arg("inspect").arg(&ds).output().unwrap();
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(text.contains("without TacStyle metadata") && text.contains("style_value column"), "{text}");
    assert!(text.contains("height 0.050 m") && text.contains("height 0.150 m"), "{text}");
    let run = tacstyle().arg("inspect").arg(&ds).arg("--json").output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert!(v["trainable"].as_str().unwrap().contains("style_value"), "{v}");
    // A lerobot-written dataset without such columns still points at its task sentences.
    let run = tacstyle().arg("inspect").arg(lerobot_fixture("wipe-tasks")).output().unwrap();
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("task sentences") && !text.contains("style_value column"), "{text}");

    // And trains with no style option: the styles are the two recorded heights.
    let ck = tmp.path().join("ck");
    let run = tacstyle()
        .args(["train", "--task", "wipe", "--epochs", "2", "--sweep-points", "0", "--data"])
        .arg(&ds)
        .arg("--out")
        .arg(&ck)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let latents: serde_json::Value = serde_json::from_slice(&std::fs::read(ck.join("latents.json")).unwrap()).unwrap();
    let text = latents.to_string();
    assert!(text.contains("height 0.050 m") && text.contains("height 0.150 m"), "{text}");
}

#[test]
fn a_policy_without_tactile_readings_trains_from_a_lerobot_dataset_and_runs_in_the_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = tmp.path().join("ck");
    train_on_lerobot_fixture(&ck, &["--tactile-key", "none", "--epochs", "2", "--sweep-points", "0"]);
    let config: serde_json::Value = serde_json::from_slice(&std::fs::read(ck.join("config.json")).unwrap()).unwrap();
    assert_eq!(config["tactile_dim"], 0);
    assert_eq!(config["features"]["tactile"], serde_json::Value::Null);
    // No tactile encoder among the weights.
    let weights = std::fs::read(ck.join("model.safetensors")).unwrap();
    let header_len = u64::from_le_bytes(weights[..8].try_into().unwrap()) as usize;
    let header = String::from_utf8_lossy(&weights[8..8 + header_len]);
    assert!(header.contains("state_enc") && !header.contains("tactile_enc"), "{header}");
    // The scene still measures its tactile summary; the policy ignores the readings.
    let run = tacstyle().args(["rollout", "--json", "--z", "0.0", "--checkpoint"]).arg(&ck).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert!(v["achieved_style"].as_f64().is_some_and(f64::is_finite), "{v}");
    let ask = tacstyle().args(["ask", "--prompt", "wipe firmly", "--checkpoint"]).arg(&ck).output().unwrap();
    assert!(ask.status.success(), "{}", String::from_utf8_lossy(&ask.stderr));
    // Without `none`, a missing tactile feature says how to go on.
    let err = tacstyle()
        .args(["train", "--style-from", "task", "--tactile-key", "observation.touch", "--data"])
        .arg(lerobot_fixture("wipe-tasks"))
        .arg("--out")
        .arg(tmp.path().join("x"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&err.stderr);
    assert!(!err.status.success() && text.contains("--tactile-key none"), "{text}");
}

#[test]
fn serve_answers_a_remote_rollout_and_stops_cleanly_on_sigterm() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = tmp.path().join("ck");
    train_on_lerobot_fixture(&ck, &["--epochs", "2", "--sweep-points", "0"]);
    // Not on a reachable address without a token.
    let refused =
        tacstyle().args(["serve", "--host", "0.0.0.0", "--port", "0", "--checkpoint"]).arg(&ck).output().unwrap();
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--token-env"));
    let (server, url) = serve_checkpoint(&ck);
    let local = tacstyle().args(["rollout", "--json", "--z", "0.1", "--checkpoint"]).arg(&ck).output().unwrap();
    let remote = tacstyle().args(["rollout", "--json", "--z", "0.1", "--remote", &url]).output().unwrap();
    assert!(remote.status.success(), "{}", String::from_utf8_lossy(&remote.stderr));
    // The same rollout; only a local checkpoint reads it back with its encoder.
    let strip = |out: &[u8]| {
        let mut v: serde_json::Value = serde_json::from_slice(out).unwrap();
        v.as_object_mut().unwrap().remove("remote");
        let encoded = v.as_object_mut().unwrap().remove("z_encoded");
        (v, encoded.is_some())
    };
    let ((local, encoded), (remote, _)) = (strip(&local.stdout), strip(&remote.stdout));
    assert_eq!(local, remote);
    assert!(encoded, "a local rollout reports z_encoded");
    // chat --remote: the server's reasoner decides, the scene runs here; the lines are those of
    // the local chat.
    let chat = |args: &[&str], log: &str| {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
        let out = chat_with(&args, &tmp.path().join(log), "wipe firmly\na bit more gently than before\n");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let here = chat(&["--checkpoint", ck.to_str().unwrap()], "local.jsonl");
    let there = chat(&["--remote", &url], "remote.jsonl");
    assert_eq!(here.lines().count(), 2, "{here}");
    assert_eq!(here, there);
    // SIGTERM: the sessions are closed and the server exits 0.
    let status = Command::new("kill").args(["-TERM", &server.id().to_string()]).status().unwrap();
    assert!(status.success());
    let out = server.wait_with_output().unwrap();
    assert!(out.status.success(), "{:?}", out.status);
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(log.contains("session opened") && log.contains("session closed") && log.contains("stopped"), "{log}");
}

#[test]
fn a_chat_resumed_from_its_log_goes_on_with_the_same_conversation() {
    let tmp = tempfile::tempdir().unwrap();
    let ck = tiny_checkpoint(tmp.path());
    let log = tmp.path().join("session.jsonl");
    let (flag, ckpt) = (std::ffi::OsStr::new("--checkpoint"), ck.as_os_str());
    let run = chat_with(&[flag, ckpt], &log, "wipe firmly\nsave this as strong mode\n");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let resume = std::ffi::OsStr::new("--resume");
    let run = chat_with(&[flag, ckpt, resume], &log, "much lighter\nstrong mode\nthe first one\n");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("resumed 2 turns"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let lines: Vec<serde_json::Value> =
        std::fs::read_to_string(&log).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 5);
    assert_eq!(lines.iter().map(|l| l["turn"].as_u64().unwrap()).collect::<Vec<_>>(), [0, 1, 2, 3, 4]);
    let z = |k: usize| lines[k]["decision"]["z"].as_f64().unwrap();
    assert!(z(2) != z(0), "much lighter moved");
    // The name given before the resume, and the first style of the whole conversation.
    assert_eq!((lines[3]["decision"]["kind"].as_str(), z(3)), (Some("absolute"), z(0)), "{}", lines[3]);
    assert_eq!(z(4), z(0), "{}", lines[4]);

    // A log without the turns (written elsewhere, or by hand) is refused by name, and so is a
    // resume of a log that is not there.
    let old = tmp.path().join("old.jsonl");
    std::fs::write(&old, "{\"turn\": 0, \"prompt\": \"wipe firmly\"}\n").unwrap();
    let run = chat_with(&[flag, ckpt, resume], &old, "");
    assert_eq!(run.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("cannot be resumed"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let run = chat_with(&[flag, ckpt, resume], &tmp.path().join("none.jsonl"), "");
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("reading the session log") && !err.contains("panicked"), "{err}");

    // A log of a style with two axes does not resume on this one-axis checkpoint, nor does a
    // turn outside its latent range; each error names the file and line, and the log is left
    // as it was.
    let mut two = lines[0].clone();
    two["turns"] = serde_json::json!([lines[0]["turns"][0], lines[0]["turns"][0]]);
    let mut far = lines[1].clone();
    far["turns"][0]["turn"]["z"] = serde_json::json!(1e6);
    for (name, line, want) in
        [("two.jsonl", two, "2 style axes in the log, 1 in this checkpoint"), ("far.jsonl", far, "outside the range")]
    {
        let bad = tmp.path().join(name);
        let text = format!("{}\n{line}\n", lines[0]);
        std::fs::write(&bad, &text).unwrap();
        let run = chat_with(&[flag, ckpt, resume], &bad, "wipe firmly\n");
        assert_eq!(run.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(want) && err.contains(&format!("{name} line 2")) && !err.contains("panicked"), "{err}");
        assert_eq!(std::fs::read_to_string(&bad).unwrap(), text, "{name}");
    }
}
