//! The CI-sized fuzz run: every target for a bounded time (TACSTYLE_FUZZ_SECONDS per target,
//! default 3), no panic allowed. The seeds themselves must read without error.

#[test]
fn every_reader_survives_mutated_input() {
    let corpus = fuzz::Corpus::build().expect("seed inputs");
    // The valid inputs read: the targets start from files the readers accept.
    data::Dataset::parse(&corpus.dataset_dir, &corpus.info, &corpus.tasks, &corpus.episodes, &corpus.data)
        .expect("the seed dataset reads");
    model::CheckpointMeta::parse(&corpus.checkpoint_dir, &corpus.config, &corpus.normalization, &corpus.latents)
        .expect("the seed checkpoint reads");
    model::check_safetensors_bytes(&corpus.safetensors).expect("the seed weights are well framed");
    let seconds: f64 = std::env::var("TACSTYLE_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(3.0);
    let crashes = std::env::temp_dir().join(format!("tacstyle-fuzz-crashes-{}", std::process::id()));
    let mut found = Vec::new();
    for t in fuzz::targets(&corpus) {
        let r = fuzz::run(&t, u64::MAX, std::time::Duration::from_secs_f64(seconds), 7, &crashes);
        eprintln!("{}: {} inputs in {:.1} s, {} panics", r.target, r.inputs, r.seconds, r.panics.len());
        assert!(r.inputs > 20, "{}: only {} inputs", r.target, r.inputs);
        found.extend(r.panics);
    }
    assert!(found.is_empty(), "inputs that panicked: {found:?}");
}

#[test]
fn the_mutator_is_seeded() {
    let base = b"{\"shape\": [7], \"x\": 1.5}".to_vec();
    let run = |seed| {
        let mut rng = fuzz::Rng::new(seed);
        (0..50).map(|_| fuzz::mutate(&base, std::slice::from_ref(&base), &mut rng)).collect::<Vec<_>>()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
    assert!(run(3).iter().any(|m| m != &base));
}
