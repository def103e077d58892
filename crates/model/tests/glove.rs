//! VLN-CE's GloVe table: the real file loads, goes into the model's embedding, and stays frozen
//! through training when the config says so; bad files are errors naming the file.

mod common;

use common::{episode, tiny};
use sasra_model::{
    backend, load_word_embeddings, Model, ModelConfig, ModelKind, SplitMix64, Trainer,
    TrainerConfig, WordEmbeddings,
};
use std::path::PathBuf;

fn real_table() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/R2R_VLNCE_v1-3_preprocessed/embeddings.json.gz")
}

fn embedding_values(model: &Model) -> Vec<f32> {
    model
        .word_embedding()
        .weight
        .val()
        .into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("values")
}

/// The embedding after one training step of a model that starts from `table`.
fn after_one_step(mut cfg: ModelConfig, table: &WordEmbeddings, freeze: bool) -> Vec<f32> {
    cfg.freeze_word_embeddings = freeze;
    let model = cfg
        .init(&backend::train_device(), 3)
        .expect("init")
        .with_word_embeddings(table)
        .expect("table fits");
    let mut trainer = Trainer::from_model(
        model,
        TrainerConfig {
            lr: 1e-2,
            ..TrainerConfig::default()
        },
    )
    .expect("trainer");
    let mut rng = SplitMix64::new(4);
    let eps = vec![episode(&cfg, vec![5, 6, 7], vec![1, 2, 0], &mut rng)];
    trainer.train_step(&eps).expect("step");
    embedding_values(&trainer.inference_model())
}

#[test]
fn the_real_glove_table_loads_and_freezes() {
    let path = real_table();
    assert!(
        path.is_file(),
        "{} is missing: the real VLN-CE R2R files are expected in ../shared/data beside the repository (CI always has them)",
        path.display()
    );
    let table = load_word_embeddings(&path).expect("the real table");
    assert_eq!((table.rows, table.dim), (2504, 50));
    assert!(table.values[..50].iter().all(|&v| v == 0.0), "row 0 is PAD");
    let cfg = tiny(ModelKind::Sasra);
    assert_eq!((cfg.vocab_size, cfg.word_embed_dim), (2504, 50));

    let frozen = after_one_step(cfg.clone(), &table, true);
    assert_eq!(frozen, table.values, "a frozen table does not train");
    let learned = after_one_step(cfg, &table, false);
    let moved = learned
        .iter()
        .zip(&table.values)
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > 0, "an unfrozen table trains");
}

#[test]
fn bad_tables_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let ragged = dir.path().join("ragged.json");
    std::fs::write(&ragged, "[[1, 2], [3]]").expect("write");
    let err = load_word_embeddings(&ragged).unwrap_err().to_string();
    assert!(
        err.contains("ragged.json") && err.contains("row 1"),
        "{err}"
    );
    let missing = dir.path().join("missing.json.gz");
    let err = load_word_embeddings(&missing).unwrap_err().to_string();
    assert!(err.contains("missing.json.gz"), "{err}");

    let small = WordEmbeddings {
        rows: 3,
        dim: 50,
        values: vec![0.0; 150],
    };
    let cfg = tiny(ModelKind::Cma);
    let err = cfg
        .init(&backend::cpu(), 0)
        .expect("init")
        .with_word_embeddings(&small)
        .unwrap_err()
        .to_string();
    assert!(err.contains("2504"), "{err}");
}
