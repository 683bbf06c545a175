//! The language-conditioned baselines' data: which styles carry preference labels ("Baseline (k)"),
//! which label each training trajectory gets, and their frozen text embeddings.

use reason::Labels;

use crate::EvalError;

/// The k labelled styles out of the sorted demonstrated ones: the two extremes, then evenly
/// spaced ones between (k = 3: extremes + middle; k = n: all).
pub fn labelled_styles(styles: &[f64], k: usize) -> Result<Vec<f64>, EvalError> {
    let mut s = styles.to_vec();
    s.sort_by(f64::total_cmp);
    s.dedup();
    let n = s.len();
    if k < 2 || k > n {
        return Err(EvalError::Unsupported(format!("--labels {k}: choose between 2 and the {n} demonstrated styles")));
    }
    let mut out: Vec<f64> = (0..k).map(|i| s[(i * (n - 1) + (k - 1) / 2) / (k - 1)]).collect();
    out.dedup();
    if out.len() != k {
        return Err(EvalError::Unsupported(format!("cannot pick {k} distinct styles out of {n}")));
    }
    Ok(out)
}

/// Per episode: its preference label, or `None` when its style is not among the labelled ones
/// (the null label, a zero embedding, as the reference does). The labels of a style are given to
/// its episodes in turn.
pub fn episode_labels(
    ds: &data::Dataset,
    labels: &Labels,
    k: usize,
) -> Result<(Vec<f64>, Vec<Option<String>>), EvalError> {
    let styles: Vec<f64> = ds.episodes.iter().map(|e| e.style_value).collect();
    let chosen = labelled_styles(&styles, k)?;
    let task = base::task_name(ds.meta.task);
    let mut seen = std::collections::BTreeMap::<i64, usize>::new();
    let mut out = Vec::with_capacity(ds.episodes.len());
    for e in &ds.episodes {
        if !chosen.iter().any(|&c| (c - e.style_value).abs() < 1e-9) {
            out.push(None);
            continue;
        }
        let mut candidates = labels.for_style(task, e.style_value, 1e-6);
        if candidates.is_empty() && !e.style_label.trim().is_empty() {
            // A dataset recorded elsewhere: its own label of the episode (the task sentence with
            // `--style-from task`) is the preference label.
            candidates = vec![e.style_label.as_str()];
        }
        if candidates.is_empty() {
            return Err(EvalError::Unsupported(format!(
                "no preference label for {task} style {} in the label file, and the episode has none",
                e.style_value
            )));
        }
        let key = (e.style_value * 1e6).round() as i64;
        let n = seen.entry(key).or_default();
        out.push(Some(candidates[*n % candidates.len()].to_string()));
        *n += 1;
    }
    Ok((chosen, out))
}

/// The embeddings and conditioning record of a `baseline` training run.
pub fn text_training(
    ds: &data::Dataset,
    labels: &Labels,
    k: usize,
    encoder: &text::TextEncoder,
) -> Result<model::TextTraining, EvalError> {
    let (chosen, per_episode) = episode_labels(ds, labels, k)?;
    let dim = encoder.dim();
    let mut cache = std::collections::BTreeMap::<String, Vec<f32>>::new();
    let mut embeddings = Vec::with_capacity(per_episode.len());
    for label in &per_episode {
        match label {
            None => embeddings.push(vec![0.0; dim]),
            Some(l) => {
                if !cache.contains_key(l) {
                    let e = encoder.embed(l).map_err(|e| EvalError::Unsupported(e.to_string()))?;
                    cache.insert(l.clone(), e);
                }
                embeddings.push(cache[l].clone());
            }
        }
    }
    let labelled = chosen
        .iter()
        .map(|&s| model::LabelledStyle {
            style_value: s,
            labels: {
                let mut v: Vec<String> = ds
                    .episodes
                    .iter()
                    .zip(&per_episode)
                    .filter(|(e, _)| (e.style_value - s).abs() < 1e-9)
                    .filter_map(|(_, l)| l.clone())
                    .collect();
                v.sort();
                v.dedup();
                v
            },
        })
        .collect();
    Ok(model::TextTraining {
        conditioning: model::TextConditioning { encoder: encoder.name(), dim, labels: k, labelled },
        embeddings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labelled_styles_pick_extremes_then_the_middle() {
        let s = [0.05, 0.075, 0.1, 0.125, 0.15];
        assert_eq!(labelled_styles(&s, 2).unwrap(), vec![0.05, 0.15]);
        assert_eq!(labelled_styles(&s, 3).unwrap(), vec![0.05, 0.1, 0.15]);
        assert_eq!(labelled_styles(&s, 5).unwrap(), s.to_vec());
        assert_eq!(labelled_styles(&[0.0, 0.5, 1.0], 3).unwrap(), vec![0.0, 0.5, 1.0]);
        assert!(labelled_styles(&s, 1).is_err());
        assert!(labelled_styles(&s, 6).is_err());
    }
}
