//! The frozen text encoder as the built-in reasoner's last resort ([`reason::Embedder`]),
//! loaded on first use so that a reasoner that never needs it starts at once.

use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

/// A text encoder folder, loaded the first time a prompt needs it.
pub struct LazyTextEncoder {
    dir: Option<PathBuf>,
    // `TextEncoder` holds burn tensors; the lock keeps the embedder `Sync` whatever they are.
    encoder: OnceLock<Result<Mutex<text::TextEncoder>, String>>,
    /// Embeddings already made (the two end labels are asked for at every fallback); bounded.
    cache: Mutex<std::collections::HashMap<String, Vec<f32>>>,
}

/// Texts whose embeddings are kept.
const CACHE_LIMIT: usize = 256;

impl LazyTextEncoder {
    /// `dir` as `--text-encoder` takes it (`None`: `$TACSTYLE_TEXT_ENCODER` or the fetched default).
    pub fn new(dir: Option<PathBuf>) -> Self {
        Self { dir, encoder: OnceLock::new(), cache: Mutex::new(std::collections::HashMap::new()) }
    }

    fn get(&self) -> Result<&Mutex<text::TextEncoder>, String> {
        self.encoder
            .get_or_init(|| {
                let dir = text::resolve_dir(self.dir.as_deref()).map_err(|e| e.to_string())?;
                text::TextEncoder::load(&dir).map(Mutex::new).map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(Clone::clone)
    }
}

impl reason::Embedder for LazyTextEncoder {
    fn embed(&self, text: &str) -> Result<Vec<f32>, String> {
        if let Some(e) = self.cache.lock().unwrap_or_else(|e| e.into_inner()).get(text) {
            return Ok(e.clone());
        }
        let enc = self.get()?;
        let e = enc.lock().unwrap_or_else(|e| e.into_inner()).embed(text).map_err(|e| e.to_string())?;
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if cache.len() < CACHE_LIMIT {
            cache.insert(text.to_string(), e.clone());
        }
        Ok(e)
    }

    fn name(&self) -> String {
        match self.encoder.get() {
            Some(Ok(e)) => e.lock().map(|e| e.name()).unwrap_or_else(|e| e.into_inner().name()),
            _ => "the text encoder".into(),
        }
    }
}
