//! Validation after each epoch, early stopping's bookkeeping, and the teacher-forced
//! diagnostics (p(STOP), accuracy per action) on training and validation trajectories.

use super::*;

impl Run {
    pub(super) fn validate_last(
        &mut self,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<(), ProtocolError> {
        let mut state = self.state.clone();
        let Some(current) = state.epochs.last_mut() else {
            return Ok(());
        };
        let epoch = current.epoch;
        let weights = self
            .dir
            .join(checkpoint_name(epoch))
            .join("checkpoint.safetensors");
        let (model, _) = load_checkpoint(&weights)?;
        let diagnostics = self.diagnose(&model, epoch, progress)?;
        let digest = file_digest(&weights)?;
        let agent = LearnedAgent::new(
            model,
            self.backbones.clone(),
            &self.cfg.map,
            &self.cfg.env,
            serde_json::json!({"run_epoch": epoch, "weights_fnv1a": digest}),
        )?;
        let out_dir = self.dir.join(format!("val/epoch_{epoch:03}"));
        let opts = EvalOptions {
            split_file: self.val_split.clone(),
            gt_file: None,
            scenes_dir: self.scenes_dir.clone(),
            env: agent.env_config().clone(),
            agent: Arc::new(agent.clone()),
            seed: self.cfg.seed,
            out_dir,
            metrics: MetricsConfig::default(),
            render_all: false,
            shard: None,
        };
        let started = Instant::now();
        let stage = Stage::Validate { epoch };
        let batch = self.cfg.protocol.eval_batch;
        let stats = evaluate_batched(&opts, Arc::new(agent), batch, &|done, total| {
            progress(Progress {
                stage,
                done,
                total,
                loss: None,
            })
        })?;
        let seconds = started.elapsed().as_secs_f64();
        self.scalars(
            epoch,
            &[
                ("val_seen/SR", stats.mean.success),
                ("val_seen/SPL", stats.mean.spl),
                ("val_seen/nDTW", stats.mean.ndtw),
                ("val_seen/NE", stats.mean.distance_to_goal),
                ("val_seen/OS", stats.mean.oracle_success),
                ("val_seen/TL", stats.mean.path_length),
                (
                    "throughput/val_episodes_per_s",
                    stats.num_episodes as f64 / seconds.max(1e-9),
                ),
            ],
        )?;
        self.log(serde_json::json!({
            "event": "validation", "epoch": epoch, "stats": stats, "seconds": seconds,
            "episodes_per_s": stats.num_episodes as f64 / seconds.max(1e-9),
        }))?;
        current.val = Some(stats);
        current.diagnostics = Some(diagnostics);
        let best = state.best.and_then(|b| state.epochs_val(b)).copied();
        let p = &self.cfg.protocol;
        after_validation(
            &mut state,
            best.as_ref(),
            epoch,
            &stats,
            p.patience,
            p.max_epochs,
        );
        self.commit(state)
    }

    /// The teacher-forced diagnostics of `model` (an epoch's weights), logged and written to
    /// TensorBoard (`diag/train/...`, `diag/val_seen/...`). The first call collects the
    /// expert's trajectories of the validation episodes into `val_store.redb` (resumable: a
    /// killed collection keeps what it committed).
    pub(super) fn diagnose(
        &self,
        model: &Model,
        epoch: usize,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<EpochDiagnostics, ProtocolError> {
        let started = Instant::now();
        let mut keys = self.store.keys()?;
        keys.retain(|k| k.0 <= self.state.round);
        keys.sort_unstable();
        let sample = seeded_subset(keys.len(), DIAGNOSTIC_EPISODES, self.cfg.seed, 0xd1a6_0000);
        let keys: Vec<_> = sample.into_iter().map(|i| keys[i]).collect();
        let train: Vec<_> = self
            .store
            .get_all(&keys)?
            .into_iter()
            .map(|t| t.data)
            .collect();
        let val = self.val_trajectories(progress)?;
        let batch = self.cfg.protocol.batch_size;
        let d = EpochDiagnostics {
            train: teacher_forced(model, &train, batch)?,
            val_seen: teacher_forced(model, &val, batch)?,
        };
        let mut scalars = d.train.scalars("diag/train");
        scalars.extend(d.val_seen.scalars("diag/val_seen"));
        let named: Vec<(&str, f64)> = scalars.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        self.scalars(epoch, &named)?;
        self.log(serde_json::json!({
            "event": "diagnostics", "epoch": epoch, "train": d.train, "val_seen": d.val_seen,
            "seconds": started.elapsed().as_secs_f64(),
        }))?;
        Ok(d)
    }

    /// The expert's trajectories of the validation episodes, collected into `val_store.redb`
    /// the first time (the same observations as the training store's round 0).
    pub(super) fn val_trajectories(
        &self,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Vec<sasra_model::EpisodeData>, ProtocolError> {
        let mut identity = self.store_identity.clone();
        if let Some(obj) = identity.as_object_mut() {
            obj.insert("split".into(), self.cfg.benchmark.val_seen.clone().into());
            obj.insert(
                "val_episodes".into(),
                serde_json::json!(self.cfg.protocol.val_episodes),
            );
        }
        let store = FeatureStore::open(&self.dir.join(VAL_STORE_FILE), &identity)?;
        let specs = pick_train(&self.val_split, None, self.cfg.seed)?;
        let have: std::collections::BTreeSet<u64> =
            store.keys()?.into_iter().map(|k| k.1).collect();
        let pending: Vec<&EpisodeSpec> = specs
            .iter()
            .filter(|s| !have.contains(&s.episode_id))
            .collect();
        if !pending.is_empty() {
            let worlds = load_worlds(&pending, &self.scenes_dir, &self.env)?;
            let walk = Walk {
                worlds: &worlds,
                policy: None,
                round: 0,
                beta: 1.0,
                stage: Stage::CollectVal,
                total: specs.len(),
            };
            self.collect_into(&store, &pending, &walk, progress)?;
        }
        let keys: Vec<_> = specs.iter().map(|s| (0, s.episode_id)).collect();
        Ok(store.get_all(&keys)?.into_iter().map(|t| t.data).collect())
    }
}
