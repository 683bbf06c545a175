//! all-MiniLM-L6-v2 from the PyPI package against token ids and embeddings computed by the
//! Python transformers library (`tests/fixtures/minilm_reference.json`, 8 sentences including
//! an empty string, odd punctuation and accents).

use std::path::{Path, PathBuf};

fn model_dir() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if text::resolve_dir(None).is_err() {
        // Fetch it the way the README does.
        let status = std::process::Command::new("bash")
            .arg(root.join("scripts/fetch_text_encoder.sh"))
            .status()
            .expect("running scripts/fetch_text_encoder.sh");
        assert!(status.success(), "fetching the text encoder failed");
    }
    text::resolve_dir(None).expect("text encoder folder")
}

#[test]
fn tokens_and_embeddings_match_the_python_reference() {
    let enc = text::TextEncoder::load(&model_dir()).expect("load");
    assert_eq!(enc.dim(), 384);
    let fixture: serde_json::Value = serde_json::from_str(include_str!("fixtures/minilm_reference.json")).unwrap();
    let sentences = fixture["sentences"].as_array().unwrap();
    assert_eq!(sentences.len(), 8);
    let mut worst = 1.0f64;
    for s in sentences {
        let text = s["text"].as_str().unwrap();
        let want_ids: Vec<u32> =
            s["input_ids"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u32).collect();
        assert_eq!(enc.token_ids(text).unwrap(), want_ids, "token ids of {text:?}");
        let want: Vec<f32> = s["embedding"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect();
        let got = enc.embed(text).unwrap();
        let cos = text::cosine(&got, &want);
        assert!(cos >= 0.9999, "cosine {cos:.6} for {text:?}");
        worst = worst.min(cos);
        let norm: f32 = got.iter().map(|x| x * x).sum::<f32>().sqrt();
        assert!((norm - 1.0).abs() < 1e-5);
    }
    eprintln!("lowest cosine similarity to the reference: {worst:.7}");
    // Different meanings give clearly different embeddings.
    let a = enc.embed("wipe the table firmly").unwrap();
    let b = enc.embed("wipe the table very gently").unwrap();
    assert!(text::cosine(&a, &b) < 0.99);
}

#[test]
fn broken_model_folders_are_clear_errors() {
    let tmp = std::env::temp_dir().join(format!("tacstyle-text-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let err = text::TextEncoder::load(&tmp).unwrap_err().to_string();
    assert!(err.contains("tokenizer.json"), "{err}");
    let src = model_dir();
    std::fs::copy(src.join("tokenizer.json"), tmp.join("tokenizer.json")).unwrap();
    std::fs::write(tmp.join("config.json"), "{\"hidden_size\": 384}").unwrap();
    let err = text::TextEncoder::load(&tmp).unwrap_err().to_string();
    assert!(err.contains("config.json"), "{err}");
    std::fs::copy(src.join("config.json"), tmp.join("config.json")).unwrap();
    std::fs::write(tmp.join("model.safetensors"), b"not a safetensors file").unwrap();
    let err = text::TextEncoder::load(&tmp).unwrap_err().to_string();
    assert!(err.contains("model.safetensors"), "{err}");
    std::fs::remove_dir_all(&tmp).unwrap();
}
