//! The training step: sharded over threads it is the full batch's step, it is reproducible
//! byte for byte, and it runs on autodiff.

mod common;

use burn::module::Module;
use common::{episode, tiny};
use sasra_model::{backend, burn, EpisodeData, ModelConfig, ModelKind, SplitMix64, Trainer};

fn batch(cfg: &ModelConfig) -> Vec<EpisodeData> {
    let mut rng = SplitMix64::new(11);
    vec![
        episode(cfg, vec![5, 6, 7, 8], vec![0, 1, 0, 0, 3], &mut rng),
        episode(cfg, vec![9, 10], vec![2, 2, 0, 3], &mut rng),
        episode(cfg, vec![4, 5, 6], vec![0, 0, 0, 1, 1, 0, 3], &mut rng),
    ]
}

/// Every parameter of the model, in visiting order.
fn weights(trainer: &Trainer) -> Vec<f32> {
    struct Collect(Vec<f32>);
    impl burn::module::ModuleVisitor for Collect {
        fn visit_float<const D: usize>(
            &mut self,
            param: &burn::module::Param<burn::tensor::Tensor<D>>,
        ) {
            let data = param.val().into_data().convert::<f32>();
            self.0.extend(data.try_to_vec::<f32>().expect("f32"));
        }
    }
    let mut c = Collect(Vec::new());
    trainer.inference_model().visit(&mut c);
    c.0
}

fn trained(cfg: &ModelConfig, shards: usize, steps: usize) -> (Vec<f32>, Vec<f32>) {
    let mut trainer = Trainer::new(
        cfg,
        sasra_model::TrainerConfig {
            lr: 1e-3,
            // Adam moves a weight by about lr * g / (|g| + eps): with torch's eps (1e-8, the
            // default), a gradient at the level of float rounding still moves its weight by a
            // good part of lr, so the same gradients summed in another shard order end in
            // weights further apart than their rounding. Burn's 1e-5 damps those: the weights
            // below compare the shard sums, not Adam's amplification of their rounding.
            adam_eps: 1e-5,
            ..Default::default()
        },
        &backend::train_device(),
        7,
    )
    .expect("trainer");
    let eps = batch(cfg);
    let losses = (0..steps)
        .map(|_| trainer.train_step_in(&eps, shards).expect("step"))
        .collect();
    (losses, weights(&trainer))
}

#[test]
fn sharded_steps_are_the_full_batch_step() {
    for kind in [ModelKind::Sasra, ModelKind::Cma] {
        let cfg = tiny(kind);
        let (loss_1, w_1) = trained(&cfg, 1, 2);
        for shards in [2, 3] {
            let (loss_n, w_n) = trained(&cfg, shards, 2);
            for (a, b) in loss_1.iter().zip(&loss_n) {
                assert!((a - b).abs() < 1e-5, "{kind:?} loss {a} vs {b} in {shards}");
            }
            let worst = w_1
                .iter()
                .zip(&w_n)
                .map(|(a, b)| (a - b).abs())
                .fold(0f32, f32::max);
            assert!(
                worst < 1e-5,
                "{kind:?}: weights differ by {worst} in {shards}"
            );
            // The step moved the weights, so the comparison above says something.
            let (_, w_0) = trained(&cfg, shards, 0);
            assert!(w_0.iter().zip(&w_n).any(|(a, b)| a != b));
        }
    }
}

#[test]
fn training_is_reproducible_byte_for_byte() {
    let cfg = tiny(ModelKind::Sasra);
    let (loss_a, w_a) = trained(&cfg, 2, 2);
    let (loss_b, w_b) = trained(&cfg, 2, 2);
    assert_eq!(loss_a, loss_b);
    assert_eq!(w_a, w_b);
}

/// With dropout on (the paper preset's 0.1), the masks come from the trainer's seed, the
/// iteration and the shard (`sasra_model::dropout`), not from burn's device RNG (which is seeded
/// from entropy): the same seed gives the same bytes, another seed other masks, and a trainer
/// whose iteration count is restored draws the masks of the step it stands at.
#[test]
fn dropout_masks_are_seeded_and_follow_the_iteration() {
    let mut cfg = tiny(ModelKind::Sasra);
    cfg.dropout = 0.3;
    let eps = batch(&cfg);
    let run = |dropout_seed: u64, steps: usize| {
        let tcfg = sasra_model::TrainerConfig {
            lr: 1e-3,
            dropout_seed,
            ..Default::default()
        };
        let mut t = Trainer::new(&cfg, tcfg, &backend::train_device(), 7).unwrap();
        let losses: Vec<f32> = (0..steps)
            .map(|_| t.train_step_in(&eps, 2).unwrap())
            .collect();
        (losses, t)
    };
    let (loss_a, a) = run(5, 2);
    let (loss_b, b) = run(5, 2);
    assert_eq!(loss_a, loss_b);
    assert_eq!(weights(&a), weights(&b));
    let (loss_c, _) = run(6, 2);
    assert_ne!(loss_a, loss_c, "another seed, other masks");
    // Dropout acts: the loss at step 0 differs from the same model's without it.
    let mut plain = cfg.clone();
    plain.dropout = 0.0;
    let mut t = Trainer::new(&plain, Default::default(), &backend::train_device(), 7).unwrap();
    assert_ne!(t.train_step_in(&eps, 2).unwrap(), loss_a[0]);
    // The second step of a trainer set to iteration 1 draws the masks of iteration 1, not 0.
    let (_, mut one) = run(5, 1);
    let (_, mut other) = run(5, 1);
    other.set_iteration(0);
    one.set_iteration(1);
    let x = one.train_step_in(&eps, 2).unwrap();
    let y = other.train_step_in(&eps, 2).unwrap();
    assert_eq!(x, loss_a[1]);
    assert_ne!(x, y);
}

#[test]
fn a_plain_model_is_put_into_training_and_a_plain_device_refused() {
    let cfg = tiny(ModelKind::Sasra);
    let model = cfg.init(&backend::cpu(), 1).expect("init");
    assert!(!model.device().is_autodiff());
    let mut trainer = Trainer::from_model(model, Default::default()).expect("trainer");
    assert!(trainer.model().device().is_autodiff());
    trainer.train_step(&batch(&cfg)).expect("a step");
    let err = Trainer::new(&cfg, Default::default(), &backend::cpu(), 1).unwrap_err();
    assert!(err.to_string().contains("autodiff"), "{err}");
}

/// A run stopped after two steps and resumed in a fresh trainer from the checkpoint and Adam's
/// saved state takes the same third step, bit for bit, as one that never stopped; without the
/// optimizer state it would not (Adam's moments and step count matter).
#[test]
fn a_trainer_resumed_from_its_checkpoint_and_optimizer_state_continues_exactly() {
    let cfg = tiny(ModelKind::Sasra);
    let eps = batch(&cfg);
    let tcfg = sasra_model::TrainerConfig {
        lr: 1e-3,
        ..Default::default()
    };
    let mut straight = Trainer::new(&cfg, tcfg.clone(), &backend::train_device(), 3).unwrap();
    for _ in 0..3 {
        straight.train_step(&eps).unwrap();
    }

    let dir = tempfile::tempdir().unwrap();
    let mut first = Trainer::new(&cfg, tcfg.clone(), &backend::train_device(), 3).unwrap();
    for _ in 0..2 {
        first.train_step(&eps).unwrap();
    }
    let weights_file =
        sasra_model::save_checkpoint(dir.path(), &first.inference_model(), &cfg).unwrap();
    let optim = dir.path().join("optimizer.bpk");
    first.save_optimizer(&optim).unwrap();
    drop(first);
    // The same state twice is the same bytes (burn keeps the state in a hash map).
    let mut twin = Trainer::new(&cfg, tcfg.clone(), &backend::train_device(), 3).unwrap();
    for _ in 0..2 {
        twin.train_step(&eps).unwrap();
    }
    let twin_optim = dir.path().join("twin.bpk");
    twin.save_optimizer(&twin_optim).unwrap();
    assert!(
        std::fs::read(&optim).unwrap() == std::fs::read(&twin_optim).unwrap(),
        "one optimizer state, two different files"
    );

    let resume = |with_optimizer: bool| {
        let (model, _) =
            sasra_model::load_checkpoint_on(&weights_file, &backend::train_device()).unwrap();
        let mut t = Trainer::from_model(model, tcfg.clone()).unwrap();
        if with_optimizer {
            t.load_optimizer(&optim).unwrap();
        }
        t.set_iteration(2);
        t.train_step(&eps).unwrap();
        weights(&t)
    };
    assert!(
        resume(true) == weights(&straight),
        "the resumed step differs"
    );
    assert!(
        resume(false) != weights(&straight),
        "the optimizer state made no difference"
    );

    // A truncated or foreign optimizer file is an error naming it.
    let bytes = std::fs::read(&optim).unwrap();
    std::fs::write(&optim, &bytes[..bytes.len() / 3]).unwrap();
    let (model, _) =
        sasra_model::load_checkpoint_on(&weights_file, &backend::train_device()).unwrap();
    let mut t = Trainer::from_model(model, tcfg.clone()).unwrap();
    let err = t.load_optimizer(&optim).unwrap_err().to_string();
    assert!(err.contains("optimizer.bpk"), "{err}");
    let other = tiny(ModelKind::Cma);
    let mut cma = Trainer::new(&other, tcfg, &backend::train_device(), 3).unwrap();
    std::fs::write(&optim, &bytes).unwrap();
    let err = cma.load_optimizer(&optim).unwrap_err().to_string();
    assert!(
        err.contains("optimizer.bpk") && err.contains("another model"),
        "{err}"
    );
}
