//! `reason` owns the online phase: turning a user's prompt into a latent style z.
//!
//! A [`StyleContext`] carries what a reasoner may know (latent range, the labels of its two
//! ends only, the previous z, the conversation); a [`Reasoner`] answers a [`Decision`]
//! {z, kind, explanation}; a [`Conversation`] validates and clamps every answer and makes it
//! the next previous z. Two reasoners: [`BuiltinReasoner`] (deterministic, offline, driven by
//! the documented `lexicon.toml`) and [`OpenAiReasoner`] (any OpenAI-compatible
//! chat-completions server, JSON-schema output, safe fallback on every failure). [`corpus`]
//! reads the prompt corpus and preference labels in its `prompts/` folder.

mod builtin;
mod calibration;
mod composite;
mod context;
mod corpus;
mod error;
mod history;
mod lexicon;
mod openai;
mod phrases;
mod quantity;
mod rewrites;
mod space;
mod tokens;

pub use builtin::{BuiltinReasoner, Embedder};
pub use calibration::Calibration;
pub use context::{Conversation, Decision, DecisionKind, EndValues, Reasoner, StyleContext, Turn, MAX_PROMPT_CHARS};
pub use corpus::{
    builtin_prompts, builtin_space_prompts, parse_prompts, parse_space_prompts, read_prompts, read_space_prompts,
    task_description, AbsolutePrompt, AxisChange, Direction, LabelLine, Labels, PromptLine, RelativePrompt,
    SpaceAbsolutePrompt, SpacePromptLine, SpaceSequence, SpaceStep, Start, BUILTIN_FOLD_PROMPTS,
    BUILTIN_WIPE_HEIGHT_SPEED_PROMPTS, BUILTIN_WIPE_PROMPTS,
};
pub use error::ReasonError;
pub use lexicon::{Form, Idiom, Lexicon, Ownership, PartOfSpeech, Pole, Related};
pub use openai::{parse_response, parse_space_response, OpenAiConfig, OpenAiReasoner, MAX_ANSWER_BYTES};
pub use space::{NamedAxis, SpaceConversation, SpaceDecision, StyleSpace};
