//! Training epochs and their checkpoints: the trainer loaded from a checkpoint, an epoch's
//! iterations with mid-epoch checkpoints, and checkpoint directories written whole.

use super::*;

pub(super) fn checkpoint_name(epoch: usize) -> String {
    format!("{CHECKPOINTS_DIR}/epoch_{epoch:03}")
}

/// Points `<dir>/<name>` at `target` (relative to `dir`), replacing the link atomically.
pub(super) fn link(dir: &Path, name: &str, target: &str) -> Result<(), ProtocolError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.link-tmp"));
    let _ = std::fs::remove_file(&tmp);
    #[cfg(unix)]
    std::os::unix::fs::symlink(target, &tmp).map_err(io(&tmp))?;
    #[cfg(not(unix))]
    {
        let _ = target;
        return Err(ProtocolError::Options {
            field: "platform",
            problem: "run directories need symbolic links (unix)".into(),
        });
    }
    std::fs::rename(&tmp, &path).map_err(io(&path))
}

impl Run {
    /// Writes the checkpoint directory `name` (relative to the run) whole or not at all: the
    /// weights and config, the run's frozen backbones (linked, not serialised again), Adam's
    /// state when training, and `info` as `trainer.json`, under a temporary name then renamed.
    pub(super) fn write_checkpoint(
        &self,
        name: &str,
        model: &Model,
        trainer: Option<&Trainer>,
        info: &serde_json::Value,
    ) -> Result<(), ProtocolError> {
        let target = self.dir.join(name);
        let tmp = target.with_file_name(format!(
            ".{}.tmp",
            target
                .file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default()
        ));
        let _ = std::fs::remove_dir_all(&tmp);
        save_checkpoint(&tmp, model, &self.cfg.model)?;
        if let Some(trainer) = trainer {
            trainer.save_optimizer(&tmp.join(OPTIMIZER))?;
        }
        let (from, to) = (self.dir.join(BACKBONES), tmp.join(BACKBONES));
        if std::fs::hard_link(&from, &to).is_err() {
            std::fs::copy(&from, &to).map_err(io(&to))?;
        }
        write_atomic(&tmp.join(TRAINER), &pretty(info))?;
        let _ = std::fs::remove_dir_all(&target);
        std::fs::rename(&tmp, &target).map_err(io(&target))
    }

    /// A trainer from `checkpoint` (weights, Adam, iteration count), or a fresh model.
    pub(super) fn load_trainer(
        &self,
        checkpoint: Option<&String>,
    ) -> Result<Trainer, ProtocolError> {
        let tcfg = TrainerConfig {
            lr: self.cfg.protocol.min_lr,
            grad_clip_norm: self.cfg.protocol.grad_clip_norm,
            adam_eps: self.cfg.protocol.adam_eps,
            shards: self.cfg.shards,
            dropout_seed: self.cfg.seed,
            ..TrainerConfig::default()
        };
        let Some(last) = checkpoint else {
            let mut model = self
                .cfg
                .model
                .init(&backend::train_device(), self.cfg.seed)?;
            if let Some(path) = &self.opts.word_embeddings {
                model = model.with_word_embeddings(&load_word_embeddings(path)?)?;
            }
            return Ok(Trainer::from_model(model, tcfg)?);
        };
        let dir = self.dir.join(last);
        let (model, _) = load_checkpoint_on(
            &dir.join("checkpoint.safetensors"),
            &backend::train_device(),
        )?;
        let mut trainer = Trainer::from_model(model, tcfg)?;
        let optim = dir.join(OPTIMIZER);
        if optim.is_file() {
            trainer.load_optimizer(&optim)?;
        }
        let info: serde_json::Value = read_json(&dir.join(TRAINER))?;
        let iteration = info["iteration"]
            .as_u64()
            .ok_or_else(|| ProtocolError::RunFile {
                path: dir.join(TRAINER),
                problem: "no `iteration`".into(),
            })?;
        trainer.set_iteration(iteration as usize);
        Ok(trainer)
    }

    pub(super) fn train_epoch(
        &mut self,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<(), ProtocolError> {
        let epoch = self.state.epochs.len();
        let round = self.state.round;
        let partial = self.state.partial.clone().filter(|p| p.epoch == epoch);
        let mut trainer = match &partial {
            Some(p) => self.load_trainer(Some(&p.checkpoint))?,
            None => self.load_trainer(self.state.last.as_ref())?,
        };
        let mut keys = self.store.keys()?;
        keys.retain(|k| k.0 <= round);
        Rng::derive(self.cfg.seed, 0xe90c_0000 + epoch as u64).shuffle(&mut keys);
        let batches: Vec<_> = keys.chunks(self.cfg.protocol.batch_size).collect();
        let n = batches.len();
        let stage = Stage::Train { epoch, round };
        let started = Instant::now();
        let mut last_save = started;
        let (mut sum, mut steps, mut lr) = (0.0f64, 0usize, 0.0);
        let (first, before, segments) = match &partial {
            Some(p) => {
                (sum, steps) = (p.loss_sum, p.steps);
                self.log(serde_json::json!({
                    "event": "epoch_resumed", "epoch": epoch, "round": round,
                    "batches": p.batches, "of": n, "seconds_before": p.seconds,
                }))?;
                (p.batches, p.seconds, p.segments + 1)
            }
            None => (0, 0.0, 1),
        };
        for (b, chunk) in batches.iter().enumerate().skip(first) {
            lr = self.cfg.protocol.lr_at(epoch as f64 + b as f64 / n as f64);
            trainer.set_lr(Some(lr));
            let data: Vec<_> = self
                .store
                .get_all(chunk)?
                .into_iter()
                .map(|t| t.data)
                .collect();
            steps += data.iter().map(|d| d.steps()).sum::<usize>();
            let loss = trainer.train_step(&data)?;
            sum += f64::from(loss);
            self.scalars(
                trainer.iteration(),
                &[("train/loss", f64::from(loss)), ("train/lr", lr)],
            )?;
            self.log(serde_json::json!({
                "event": "iteration", "epoch": epoch, "round": round,
                "iteration": trainer.iteration(), "loss": loss, "lr": lr,
            }))?;
            let due = self
                .opts
                .save_every
                .is_some_and(|every| last_save.elapsed() >= every);
            if due && b + 1 < n {
                self.save_partial(
                    &trainer,
                    PartialEpoch {
                        epoch,
                        batches: b + 1,
                        checkpoint: format!("{CHECKPOINTS_DIR}/partial_{epoch:03}_{:06}", b + 1),
                        loss_sum: sum,
                        steps,
                        seconds: before + started.elapsed().as_secs_f64(),
                        segments,
                    },
                )?;
                last_save = Instant::now();
            }
            progress(Progress {
                stage,
                done: b + 1,
                total: n,
                loss: Some(loss),
            });
        }
        let seconds = before + started.elapsed().as_secs_f64();
        let mean_loss = sum / n.max(1) as f64;
        self.scalars(
            epoch,
            &[
                ("train/epoch_mean_loss", mean_loss),
                (
                    "throughput/train_steps_per_s",
                    steps as f64 / seconds.max(1e-9),
                ),
            ],
        )?;
        let name = checkpoint_name(epoch);
        let info = serde_json::json!({
            "epoch": epoch, "round": round, "iteration": trainer.iteration(),
        });
        self.write_checkpoint(&name, &trainer.inference_model(), Some(&trainer), &info)?;
        self.log(serde_json::json!({
            "event": "epoch", "epoch": epoch, "round": round, "iterations": n,
            "mean_loss": mean_loss, "seconds": seconds, "segments": segments,
            "steps_per_s": steps as f64 / seconds.max(1e-9),
        }))?;
        let mut state = self.state.clone();
        state.partial = None;
        state.epochs.push(EpochResult {
            epoch,
            round,
            iterations: n,
            mean_loss,
            last_lr: lr,
            val: None,
            diagnostics: None,
        });
        state.epochs_in_round += 1;
        state.last = Some(name);
        self.commit(state)
    }

    /// Commits a mid-epoch checkpoint: written whole under a new name, then named by the state
    /// (the previous one is removed by the commit).
    pub(super) fn save_partial(
        &mut self,
        trainer: &Trainer,
        p: PartialEpoch,
    ) -> Result<(), ProtocolError> {
        let info = serde_json::json!({
            "epoch": p.epoch, "round": self.state.round, "iteration": trainer.iteration(),
            "batches": p.batches,
        });
        self.write_checkpoint(
            &p.checkpoint,
            &trainer.inference_model(),
            Some(trainer),
            &info,
        )?;
        let mut state = self.state.clone();
        state.partial = Some(p);
        self.commit(state)
    }
}
