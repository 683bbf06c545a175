//! BERT encoder forward pass (inference only) on burn, with weights read from a Hugging Face
//! `model.safetensors`. Post-norm layers, exact (erf) GELU, absolute position embeddings, token
//! type 0 — the architecture of all-MiniLM-L6-v2 and other `BertModel` checkpoints.

use std::path::Path;

use burn::tensor::activation::{gelu, softmax};
use burn::tensor::{Device, Int, Tensor, TensorData};
use serde::Deserialize;

use crate::{file_err, TextError};

/// The fields of a BERT `config.json` that the forward pass needs.
#[derive(Clone, Debug, Deserialize)]
pub struct BertConfig {
    pub vocab_size: usize,
    pub hidden_size: usize,
    pub num_hidden_layers: usize,
    pub num_attention_heads: usize,
    pub intermediate_size: usize,
    pub max_position_embeddings: usize,
    #[serde(default = "two")]
    pub type_vocab_size: usize,
    #[serde(default = "eps")]
    pub layer_norm_eps: f64,
    #[serde(default = "gelu_name")]
    pub hidden_act: String,
    #[serde(default)]
    pub model_type: Option<String>,
}

fn two() -> usize {
    2
}
fn eps() -> f64 {
    1e-12
}
fn gelu_name() -> String {
    "gelu".into()
}

struct Dense {
    /// [in, out]
    w: Tensor<2>,
    b: Tensor<1>,
}

impl Dense {
    fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        x.matmul(self.w.clone()) + self.b.clone().unsqueeze::<2>()
    }
}

struct Norm {
    gamma: Tensor<1>,
    beta: Tensor<1>,
    eps: f64,
}

impl Norm {
    fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let mean = x.clone().mean_dim(1);
        let centered = x - mean;
        let var = centered.clone().powi_scalar(2).mean_dim(1);
        let normed = centered / var.add_scalar(self.eps).sqrt();
        normed * self.gamma.clone().unsqueeze::<2>() + self.beta.clone().unsqueeze::<2>()
    }
}

struct Layer {
    q: Dense,
    k: Dense,
    v: Dense,
    attn_out: Dense,
    attn_norm: Norm,
    inter: Dense,
    out: Dense,
    out_norm: Norm,
}

pub(crate) struct Bert {
    pub(crate) config: BertConfig,
    word: Tensor<2>,
    position: Tensor<2>,
    token_type: Tensor<2>,
    emb_norm: Norm,
    layers: Vec<Layer>,
    device: Device,
}

/// Reads f32 tensors out of a safetensors file, with or without a `bert.` prefix.
struct Weights<'a> {
    st: safetensors::SafeTensors<'a>,
    prefix: &'static str,
    path: &'a Path,
    device: Device,
}

impl Weights<'_> {
    fn raw(&self, name: &str, shape: &[usize]) -> Result<Vec<f32>, TextError> {
        let full = format!("{}{name}", self.prefix);
        let view = self.st.tensor(&full).map_err(|e| file_err(self.path, format!("tensor {full}: {e}")))?;
        if view.dtype() != safetensors::Dtype::F32 {
            return Err(file_err(self.path, format!("tensor {full} is {:?}, only F32 is supported", view.dtype())));
        }
        if view.shape() != shape {
            return Err(file_err(self.path, format!("tensor {full} has shape {:?}, expected {shape:?}", view.shape())));
        }
        let v: Vec<f32> = view.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        if v.iter().any(|x| !x.is_finite()) {
            return Err(file_err(self.path, format!("tensor {full} holds non-finite values")));
        }
        Ok(v)
    }

    fn matrix(&self, name: &str, rows: usize, cols: usize) -> Result<Tensor<2>, TextError> {
        Ok(Tensor::from_data(TensorData::new(self.raw(name, &[rows, cols])?, [rows, cols]), &self.device))
    }

    fn vector(&self, name: &str, n: usize) -> Result<Tensor<1>, TextError> {
        Ok(Tensor::from_data(TensorData::new(self.raw(name, &[n])?, [n]), &self.device))
    }

    /// A Linear layer: stored as [out, in], kept as [in, out].
    fn dense(&self, name: &str, inp: usize, out: usize) -> Result<Dense, TextError> {
        Ok(Dense {
            w: self.matrix(&format!("{name}.weight"), out, inp)?.transpose(),
            b: self.vector(&format!("{name}.bias"), out)?,
        })
    }

    fn norm(&self, name: &str, n: usize, eps: f64) -> Result<Norm, TextError> {
        Ok(Norm {
            gamma: self.vector(&format!("{name}.weight"), n)?,
            beta: self.vector(&format!("{name}.bias"), n)?,
            eps,
        })
    }
}

impl Bert {
    pub(crate) fn load(dir: &Path) -> Result<Self, TextError> {
        let cfg_path = dir.join("config.json");
        let text = std::fs::read_to_string(&cfg_path).map_err(|e| file_err(&cfg_path, e))?;
        let config: BertConfig = serde_json::from_str(&text).map_err(|e| file_err(&cfg_path, e))?;
        if let Some(t) = &config.model_type {
            if !matches!(t.as_str(), "bert" | "roberta" | "xlm-roberta") {
                return Err(file_err(&cfg_path, format!("model_type `{t}` is not a BERT-family encoder")));
            }
        }
        if config.hidden_act != "gelu" {
            return Err(file_err(
                &cfg_path,
                format!("hidden_act `{}` is not supported (only gelu)", config.hidden_act),
            ));
        }
        let (h, nh) = (config.hidden_size, config.num_attention_heads);
        if h == 0 || nh == 0 || h % nh != 0 {
            return Err(file_err(&cfg_path, format!("hidden_size {h} is not a multiple of {nh} heads")));
        }
        let w_path = dir.join("model.safetensors");
        let bytes = std::fs::read(&w_path).map_err(|e| file_err(&w_path, e))?;
        let st = safetensors::SafeTensors::deserialize(&bytes).map_err(|e| file_err(&w_path, e))?;
        let prefix = if st.tensor("bert.embeddings.word_embeddings.weight").is_ok() { "bert." } else { "" };
        let device = Device::default();
        let w = Weights { st, prefix, path: &w_path, device: device.clone() };
        let eps = config.layer_norm_eps;
        let mut layers = Vec::with_capacity(config.num_hidden_layers);
        for i in 0..config.num_hidden_layers {
            let p = format!("encoder.layer.{i}");
            layers.push(Layer {
                q: w.dense(&format!("{p}.attention.self.query"), h, h)?,
                k: w.dense(&format!("{p}.attention.self.key"), h, h)?,
                v: w.dense(&format!("{p}.attention.self.value"), h, h)?,
                attn_out: w.dense(&format!("{p}.attention.output.dense"), h, h)?,
                attn_norm: w.norm(&format!("{p}.attention.output.LayerNorm"), h, eps)?,
                inter: w.dense(&format!("{p}.intermediate.dense"), h, config.intermediate_size)?,
                out: w.dense(&format!("{p}.output.dense"), config.intermediate_size, h)?,
                out_norm: w.norm(&format!("{p}.output.LayerNorm"), h, eps)?,
            });
        }
        Ok(Self {
            word: w.matrix("embeddings.word_embeddings.weight", config.vocab_size, h)?,
            position: w.matrix("embeddings.position_embeddings.weight", config.max_position_embeddings, h)?,
            token_type: w.matrix("embeddings.token_type_embeddings.weight", config.type_vocab_size, h)?,
            emb_norm: w.norm("embeddings.LayerNorm", h, eps)?,
            layers,
            device,
            config,
        })
    }

    /// Mean over tokens of the last hidden states of one unpadded sequence.
    pub(crate) fn mean_pooled(&self, ids: &[u32]) -> Result<Vec<f32>, TextError> {
        let l = ids.len();
        if l == 0 {
            return Err(TextError::Model("no tokens".into()));
        }
        if let Some(bad) = ids.iter().find(|&&i| i as usize >= self.config.vocab_size) {
            return Err(TextError::Model(format!("token id {bad} outside the vocabulary")));
        }
        let h = self.config.hidden_size;
        let nh = self.config.num_attention_heads;
        let dh = h / nh;
        let idx = Tensor::<1, Int>::from_data(
            TensorData::new(ids.iter().map(|&i| i as i64).collect::<Vec<_>>(), [l]),
            &self.device,
        );
        let mut x = self.word.clone().select(0, idx)
            + self.position.clone().narrow(0, 0, l)
            + self.token_type.clone().narrow(0, 0, 1);
        x = self.emb_norm.forward(x);
        let scale = 1.0 / (dh as f64).sqrt();
        for layer in &self.layers {
            let heads = |t: Tensor<2>| t.reshape([l, nh, dh]).swap_dims(0, 1); // [nh, l, dh]
            let q = heads(layer.q.forward(x.clone()));
            let k = heads(layer.k.forward(x.clone()));
            let v = heads(layer.v.forward(x.clone()));
            let w = softmax(q.matmul(k.swap_dims(1, 2)).mul_scalar(scale), 2);
            let ctx = w.matmul(v).swap_dims(0, 1).reshape([l, h]);
            x = layer.attn_norm.forward(x + layer.attn_out.forward(ctx));
            let ff = layer.out.forward(gelu(layer.inter.forward(x.clone())));
            x = layer.out_norm.forward(x + ff);
        }
        let pooled = x.mean_dim(0).reshape([h]);
        let v: Vec<f32> = pooled
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|e| TextError::Model(format!("reading the embedding: {e:?}")))?;
        Ok(v)
    }
}
