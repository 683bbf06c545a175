//! The crate's error type.

/// Errors of this crate (reasoners themselves never fail; they fall back).
#[derive(Debug, thiserror::Error)]
pub enum ReasonError {
    #[error("lexicon: {0}")]
    Lexicon(String),
    #[error("style context: {0}")]
    Context(String),
    #[error("prompt corpus: {0}")]
    Corpus(String),
}
